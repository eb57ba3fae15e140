//! FNV-1a (64 bit), the one non-cryptographic hash of avsim: stable across platforms, processes and
//! Rust versions (unlike `std`'s `DefaultHasher`), and usable in `const` items. It names and
//! checks the stored acoustic fields (`acoustics::store`) and seeds each built-in sound from its
//! name (`audio::sound_bank`), so changing it changes both.

/// FNV-1a's offset basis: the hash of no bytes.
pub const FNV1A_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a's 64-bit prime.
const FNV1A_PRIME: u64 = 0x0000_0100_0000_01b3;

/// FNV-1a of `bytes`.
pub const fn fnv1a(bytes: &[u8]) -> u64 {
    fnv1a_extend(FNV1A_OFFSET, bytes)
}

/// FNV-1a over `bytes`, continuing from `hash` (the hash of what came before, or
/// [`FNV1A_OFFSET`]): `fnv1a_extend(fnv1a(a), b) == fnv1a(a ++ b)`.
pub const fn fnv1a_extend(mut hash: u64, bytes: &[u8]) -> u64 {
    // A `while` loop: iterators are not allowed in a `const fn`.
    let mut i = 0;
    while i < bytes.len() {
        hash = (hash ^ bytes[i] as u64).wrapping_mul(FNV1A_PRIME);
        i += 1;
    }
    hash
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_reference_vectors_and_extends() {
        // The FNV reference values (Fowler, Noll, Vo: test vectors of FNV-1a 64).
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a(b"foobar"), 0x8594_4171_f739_67e8);
        assert_eq!(fnv1a_extend(fnv1a(b"foo"), b"bar"), fnv1a(b"foobar"));
    }
}
