"""A test set of real recordings, assembled from openly licensed sound packages that Debian ships.

    python benchmarks/recordings.py install [--root ~/.cache/avsim/recordings]
    python benchmarks/recordings.py list            # the curated sources, no download

`install` downloads the packages named in `SOURCES` with `apt-get download` (no package is
installed; `sox` is, with `apt-get install`, when it is missing), unpacks them with `dpkg-deb -x`,
converts each chosen file to 44.1 kHz mono 16-bit WAV with sox (levels kept as recorded: a mix of
two channels is their mean) and writes `sound_dir` folders under the root, outside the repository
(the files keep their licences, most of which ask for attribution or share-alike, so they are not
committed):

    ROOT/dev/test/*.wav              the DEV part: look at it while developing
    ROOT/held_out/test/*.wav         the HELD-OUT part: only evaluate on it
    ROOT/{dev,held_out}_short/test/  clips shorter than SHORT_S
    ROOT/{dev,held_out}_long/test/   clips of LONG_S or more
    ROOT/manifest.json               one row per file (as `benchmarks/recordings_manifest.json`)

Each folder is a `sound_dir` for `sounds="files"` (only `test/`, so use it with `split="test"`).
The split is deterministic: within each (group, length) cell the files are ordered by a SHA-256 of
their id and dealt alternately to DEV and HELD-OUT, DEV first, so every cell with two files has
both parts. Packages and their files are pinned by path; a Debian update that renames a file makes
`install` fail naming it.

Kinds: `recorded` files are microphone recordings (the package or the file's own notice says
so, e.g. OpenSFX's per-file credits of freesound recordings); `designed` files are desktop-theme
event sounds whose making the package does not tell (some are edited recordings, some synthesised):
they stand for the alarms and phones a home has, not for microphone recordings. Files recorded
below 16 kHz (telephony prompts, old game effects) are left out: the agent hears up to 8 kHz.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import wave
from dataclasses import dataclass
from pathlib import Path

#: Where `install` puts the folders unless told otherwise.
DEFAULT_ROOT = Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "avsim" / "recordings"
#: The manifest kept in the repository (the same rows `install` writes).
MANIFEST = Path(__file__).with_name("recordings_manifest.json")
#: Output sample rate, Hz (SoundSpaces' rate).
RATE_HZ = 44_100
#: Length groups, seconds: short clips are shorter than SHORT_S, longer ones at least LONG_S.
SHORT_S = 1.5
LONG_S = 2.0
#: Excerpt taken from music tracks (minutes long): start and length, seconds.
MUSIC_EXCERPT_S = (30.0, 8.0)

#: The coarse groups the recordings and the bank's categories are compared in, with the bank's
#: categories that fall in each (`avsim.sound_info(name)["category"]`).
GROUPS: dict[str, tuple[str, ...]] = {
    "phones": ("telephone",),
    "alarms": ("alarm", "siren", "doorbell", "beeps"),
    "speech": ("speech", "baby_cry"),
    "music": ("music", "piano", "guitar", "bells"),
    "impacts": ("knocking", "clock", "typing"),
    "footsteps": ("footsteps",),
    "animals": ("dog", "bird"),
    "water": ("water", "rain"),
    "machines": ("fan", "engine", "vacuum"),
}

#: Where each package keeps its sounds, below the unpacked package's root.
PACKAGE_DIRS = {
    "alsa-utils": "usr/share/sounds/alsa",
    "sound-theme-freedesktop": "usr/share/sounds/freedesktop/stereo",
    "oxygen-sounds": "usr/share/sounds",
    "deepin-sound-theme": "usr/share/sounds/deepin/stereo",
    "yaru-theme-sound": "usr/share/sounds/Yaru/stereo",
    "sound-icons": "usr/share/sounds/sound-icons",
    "tuxpaint-data": "usr/share/tuxpaint/sounds",
    "bucklespring-data": "usr/share/buckle/wav",
    "ktuberling-data": "usr/share/ktuberling/sounds/en",
    "colobot-common-sounds": "usr/share/games/colobot/music",
    "openttd-opensfx": "usr/share/games/openttd/baseset/opensfx",
}

#: Licence of each package's sound files (from its `debian/copyright`), where one covers them all.
PACKAGE_LICENCES = {
    "alsa-utils": "GPL-2",
    "oxygen-sounds": "LGPL-3.0-or-later",
    "deepin-sound-theme": "GPL-3+",
    "yaru-theme-sound": "CC-BY-SA-4.0",
    "sound-icons": "GPL-2+",
    "tuxpaint-data": "GPL-2+",
    "bucklespring-data": "GPL-2+",
    "ktuberling-data": "GPL-2+",
    "colobot-common-sounds": "GPL-3+",
    "openttd-opensfx": "per file (CC-BY-3.0, CC-BY-SA-3.0 or CC0-1.0, in each file's credit)",
}

#: sound-theme-freedesktop's files carry their own licences (its `debian/copyright`).
FREEDESKTOP_LICENCES = {
    "alarm-clock-elapsed": "CC-BY-SA-3.0",
    "audio-channel-front-center": "GPL-2+",
    "bell": "CC-BY-3.0",
    "complete": "CC-BY-3.0",
    "camera-shutter": "CC-BY-SA-3.0",
    "phone-incoming-call": "GPL-2+",
    "message-new-instant": "GPL-2+",
    "dialog-warning": "CC-BY-SA-3.0",
    "suspend-error": "CC-BY-SA-3.0",
    "trash-empty": "CC-BY-3.0",
}


@dataclass(frozen=True)
class Source:
    """One chosen file: `path` below the package's sound folder (`#N` for entry N of OpenSFX's
    catalogue), the bank category it is closest to and its coarse group, and its kind."""

    package: str
    path: str
    category: str
    group: str
    kind: str = "recorded"


def _many(package: str, paths: str, category: str, group: str, kind: str = "recorded") -> list[Source]:
    return [Source(package, p, category, group, kind) for p in paths.split()]


#: The curated set. OpenSFX entries are recordings credited in the catalogue itself.
SOURCES: list[Source] = [
    # phones
    Source("sound-theme-freedesktop", "phone-incoming-call.oga", "telephone", "phones", "designed"),
    Source("oxygen-sounds", "Oxygen-Im-Phone-Ring.ogg", "telephone", "phones", "designed"),
    Source("sound-theme-freedesktop", "message-new-instant.oga", "telephone", "phones", "designed"),
    # alarms, bells, beeps
    Source("sound-theme-freedesktop", "alarm-clock-elapsed.oga", "alarm", "alarms"),
    Source("openttd-opensfx", "#14", "alarm", "alarms"),  # level crossing bell
    Source("openttd-opensfx", "#3", "siren", "alarms"),  # factory whistle
    Source("openttd-opensfx", "#35", "alarm", "alarms"),  # car horn
    Source("openttd-opensfx", "#21", "beeps", "alarms"),
    Source("openttd-opensfx", "#22", "beeps", "alarms"),  # morse
    Source("sound-theme-freedesktop", "bell.oga", "doorbell", "alarms", "designed"),
    Source("sound-theme-freedesktop", "dialog-warning.oga", "beeps", "alarms", "designed"),
    Source("sound-theme-freedesktop", "suspend-error.oga", "beeps", "alarms", "designed"),
    Source("oxygen-sounds", "Oxygen-Sys-Warning.ogg", "beeps", "alarms", "designed"),
    Source("oxygen-sounds", "Oxygen-Sys-App-Error-Critical.ogg", "alarm", "alarms", "designed"),
    Source("deepin-sound-theme", "dialog-error-critical.wav", "alarm", "alarms", "designed"),
    Source("deepin-sound-theme", "power-unplug-battery-low.wav", "beeps", "alarms", "designed"),
    Source("yaru-theme-sound", "battery-low.oga", "beeps", "alarms", "designed"),
    Source("yaru-theme-sound", "bell.oga", "doorbell", "alarms", "designed"),
    Source("tuxpaint-data", "typewriterbell.wav", "doorbell", "alarms"),
    # speech (one voice reading channel names; children's-game words; a giggle, an audience)
    *_many(
        "alsa-utils",
        "Front_Center.wav Front_Left.wav Front_Right.wav Rear_Center.wav Rear_Left.wav Rear_Right.wav "
        "Side_Left.wav Side_Right.wav",
        "speech",
        "speech",
    ),
    *_many(
        "ktuberling-data",
        "ball.ogg coat.ogg earring.ogg egypt_camel.ogg flower.ogg moon_astronaut.ogg moon_satellite.ogg "
        "moustache.ogg pizzeria_pineapple.ogg spectacles.ogg sunglasses.ogg tv_bicycle.ogg umbrella.ogg "
        "pizzeria_mushroom.ogg",
        "speech",
        "speech",
    ),
    *_many("tuxpaint-data", "youcannot.wav areyousure.wav tuxok.wav giggle.wav", "speech", "speech"),
    Source("openttd-opensfx", "#30", "speech", "speech"),  # "oooh" of a crowd
    Source("openttd-opensfx", "#29", "speech", "speech"),  # applause
    # music: recorded instrument samples and excerpts of game music
    *_many(
        "sound-icons",
        "cembalo-1.wav cembalo-3.wav cembalo-10.wav trumpet-1.wav trumpet-12.wav violoncello-7.wav "
        "xylofon.wav chord-7.wav pipe.wav percussion-10.wav percussion-28.wav percussion-50.wav",
        "music",
        "music",
    ),
    *_many("sound-icons", "piano-3.wav electric-piano-3.wav klavichord-4.wav", "piano", "music"),
    *_many("sound-icons", "guitar-12.wav guitar-13.wav", "guitar", "music"),
    *_many("sound-icons", "cymbaly-1.wav", "bells", "music"),
    *_many(
        "colobot-common-sounds",
        "music003.ogg music005.ogg music008.ogg music011.ogg Constructive.ogg Prototype.ogg",
        "music",
        "music",
    ),
    # impacts: crashes, drops, clicks, keys of a buckling-spring keyboard
    *[
        Source("openttd-opensfx", f"#{i}", "knocking", "impacts")
        for i in (15, 16, 17, 18, 19, 23, 31, 32, 39, 54)
    ],
    *_many(
        "tuxpaint-data", "stamp.wav keyclick.wav line_start.wav paint1.wav eraser1.wav", "knocking", "impacts"
    ),
    Source("sound-theme-freedesktop", "camera-shutter.oga", "clock", "impacts"),
    *_many(
        "bucklespring-data",
        "01-0.wav 0b-1.wav 10-0.wav 17-0.wav 1c-1.wav 1e-0.wav 24-1.wav 2a-0.wav 39-0.wav 3b-1.wav 44-0.wav",
        "typing",
        "impacts",
    ),
    # animals
    *[Source("openttd-opensfx", f"#{i}", "dog", "animals") for i in (36, 37, 38, 67, 68)],
    *[Source("openttd-opensfx", f"#{i}", "bird", "animals") for i in (66, 72)],
    *_many("sound-icons", "canary-long.wav cockchafer-gentleman-1.wav", "bird", "animals"),
    # water
    *[Source("openttd-opensfx", f"#{i}", "water", "water") for i in (2, 46, 47, 49)],
    *_many("sound-icons", "glass-water-1.wav", "water", "water"),
    *_many("tuxpaint-data", "bubble.wav", "water", "water"),
    # machines, engines, wind
    *[
        Source("openttd-opensfx", f"#{i}", "engine", "machines")
        for i in (4, 5, 8, 9, 10, 24, 25, 27, 28, 59, 61, 65, 71)
    ],
    *[Source("openttd-opensfx", f"#{i}", "vacuum", "machines") for i in (11, 12, 13, 33, 40, 56)],
    *[Source("openttd-opensfx", f"#{i}", "fan", "machines") for i in (52, 57)],  # wind
    Source("openttd-opensfx", "#20", "clock", "impacts"),  # cash till
]


def sound_id(source: Source) -> str:
    """The file stem: a short package tag and the file's name, lower case, `[a-z0-9_]` only (the
    bank's built-in names cannot clash: none has a `rec_` prefix)."""
    tag = source.package.split("-")[0]
    stem = source.path.lstrip("#").rsplit(".", 1)[0]
    return "rec_" + re.sub(r"[^a-z0-9]+", "_", f"{tag}_{stem}".lower()).strip("_")


def _opensfx_entries(catalogue: Path) -> list[tuple[str, bytes]]:
    """(credit text, RIFF WAV bytes) of each entry of an OpenTTD sound catalogue (`.cat`: a table
    of (offset, size) u32 pairs whose first offset, less its top bit, is 8 × the entry count;
    each entry a length-prefixed name, here the sound's credit and licence, then a WAV file)."""
    data = catalogue.read_bytes()
    count = (struct.unpack_from("<I", data, 0)[0] & 0x7FFF_FFFF) // 8
    entries = []
    for i in range(count):
        offset, size = struct.unpack_from("<II", data, 8 * i)
        offset &= 0x7FFF_FFFF
        name_len = data[offset]
        credit = data[offset + 1 : offset + 1 + name_len].rstrip(b"\0").decode("latin-1")
        entries.append((credit, data[offset + 1 + name_len : offset + size]))
    return entries


def _licence(source: Source, credit: str | None) -> str:
    if credit is not None:
        match = re.search(r"License: (.*?)\.?$", credit)
        return match.group(1) if match else "unstated"
    if source.package == "sound-theme-freedesktop":
        return FREEDESKTOP_LICENCES[source.path.rsplit(".", 1)[0]]
    return PACKAGE_LICENCES[source.package]


def _run(cmd: list[str], **kwargs: object) -> None:
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, **kwargs)  # type: ignore[call-overload]


def _ensure_sox() -> None:
    if shutil.which("sox") is None:
        print("installing sox (apt-get install sox libsox-fmt-all)", file=sys.stderr)
        _run(["apt-get", "install", "-y", "-q", "sox", "libsox-fmt-all"])


def _unpack(packages: list[str], work: Path) -> dict[str, Path]:
    """Download the packages' .deb files into `work` and unpack each; returns their roots."""
    debs = work / "debs"
    debs.mkdir(parents=True, exist_ok=True)
    _run(["apt-get", "download", *packages], cwd=debs)
    roots = {}
    for package in packages:
        matches = sorted(debs.glob(f"{package}_*.deb"))
        if not matches:
            raise SystemExit(f"apt-get download gave no .deb for {package}")
        root = work / "unpacked" / package
        root.mkdir(parents=True, exist_ok=True)
        _run(["dpkg-deb", "-x", str(matches[-1]), str(root)])
        roots[package] = root
    return roots


def _native_rate(path: Path) -> int:
    out = subprocess.run(["soxi", "-r", str(path)], check=True, capture_output=True, text=True).stdout
    return int(out.strip())


def _convert(source_file: Path, out: Path, excerpt: tuple[float, float] | None) -> None:
    cmd = ["sox", "-q", str(source_file), "-r", str(RATE_HZ), "-c", "1", "-b", "16", str(out)]
    if excerpt is not None:
        cmd += ["trim", str(excerpt[0]), str(excerpt[1])]
    _run(cmd)


def _duration_s(path: Path) -> float:
    with wave.open(str(path)) as w:
        return w.getnframes() / w.getframerate()


def length_group(duration_s: float) -> str:
    """`short` (< SHORT_S), `long` (≥ LONG_S) or `mid` (in neither group)."""
    return "short" if duration_s < SHORT_S else "long" if duration_s >= LONG_S else "mid"


def assign_parts(rows: list[dict[str, object]]) -> None:
    """Set each row's `part` (`dev` or `held_out`): per (group, length) cell, ordered by the
    SHA-256 of the id, alternately, DEV first."""
    cells: dict[tuple[str, str], list[dict[str, object]]] = {}
    for row in rows:
        cells.setdefault((str(row["group"]), str(row["length"])), []).append(row)
    for members in cells.values():
        members.sort(key=lambda r: hashlib.sha256(str(r["file"]).encode()).hexdigest())
        for i, row in enumerate(members):
            row["part"] = "dev" if i % 2 == 0 else "held_out"


def install(root: Path, work: Path | None = None) -> list[dict[str, object]]:
    """Build every folder under `root` (replacing what was there); returns the manifest rows."""
    _ensure_sox()
    packages = sorted({s.package for s in SOURCES})
    with tempfile.TemporaryDirectory(prefix="avsim-recordings-") as tmp:
        work = work or Path(tmp)
        roots = _unpack(packages, work)
        converted = work / "converted"
        converted.mkdir(exist_ok=True)
        opensfx = _opensfx_entries(roots["openttd-opensfx"] / PACKAGE_DIRS["openttd-opensfx"] / "opensfx.cat")
        rows: list[dict[str, object]] = []
        for source in SOURCES:
            name = sound_id(source)
            credit = None
            if source.path.startswith("#"):
                credit, body = opensfx[int(source.path[1:])]
                original = work / f"{name}.orig.wav"
                original.write_bytes(body)
            else:
                original = roots[source.package] / PACKAGE_DIRS[source.package] / source.path
                if not original.is_file():
                    raise SystemExit(f"{source.package} has no {original} (the package changed?)")
            rate = _native_rate(original)
            if rate < 16_000:
                raise SystemExit(f"{original} is recorded at {rate} Hz, below the 16 kHz this set keeps")
            out = converted / f"{name}.wav"
            _convert(original, out, MUSIC_EXCERPT_S if source.package == "colobot-common-sounds" else None)
            duration = _duration_s(out)
            rows.append(
                {
                    "file": f"{name}.wav",
                    "package": source.package,
                    "source_path": source.path if credit is None else f"opensfx.cat {source.path}",
                    "credit": credit,
                    "licence": _licence(source, credit),
                    "kind": source.kind,
                    "category": source.category,
                    "group": source.group,
                    "native_rate_hz": rate,
                    "duration_s": round(duration, 3),
                    "length": length_group(duration),
                }
            )
        assign_parts(rows)
        if root.exists():
            shutil.rmtree(root)
        for row in rows:
            part, length = str(row["part"]), str(row["length"])
            folders = [root / part / "test"]
            if length != "mid":
                folders.append(root / f"{part}_{length}" / "test")
            for folder in folders:
                folder.mkdir(parents=True, exist_ok=True)
                shutil.copyfile(converted / str(row["file"]), folder / str(row["file"]))
    text = json.dumps(rows, indent=1, ensure_ascii=False) + "\n"
    (root / "manifest.json").write_text(text)
    return rows


def load_manifest(root: Path = DEFAULT_ROOT) -> list[dict[str, object]]:
    """The rows of an installed set (`root/manifest.json`), or of the repository's manifest."""
    path = root / "manifest.json"
    return json.loads((path if path.is_file() else MANIFEST).read_text())


def installed(root: Path = DEFAULT_ROOT) -> bool:
    """Whether `install` has built `root` (its manifest and DEV folder exist)."""
    return (root / "manifest.json").is_file() and (root / "dev" / "test").is_dir()


def summary(rows: list[dict[str, object]]) -> str:
    """Counts per group and part, short/long, as a markdown table."""
    lines = [
        "| group | DEV short | DEV long | HELD-OUT short | HELD-OUT long | others (1.5–2 s) |",
        "|---|---:|---:|---:|---:|---:|",
    ]
    for group in GROUPS:
        members = [r for r in rows if r["group"] == group]

        def count(part: str, length: str, members: list[dict[str, object]] = members) -> int:
            return sum(r["part"] == part and r["length"] == length for r in members)

        mid = sum(r["length"] == "mid" for r in members)
        cells = [
            count("dev", "short"),
            count("dev", "long"),
            count("held_out", "short"),
            count("held_out", "long"),
            mid,
        ]
        lines.append(f"| {group} | " + " | ".join(str(c) for c in cells) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    sub = parser.add_subparsers(dest="command", required=True)
    inst = sub.add_parser("install", help="download, convert and split the recordings")
    inst.add_argument(
        "--root", type=Path, default=DEFAULT_ROOT, help=f"where to build (default {DEFAULT_ROOT})"
    )
    inst.add_argument(
        "--update-manifest", action="store_true", help=f"also write {MANIFEST.name} in the repo"
    )
    sub.add_parser("list", help="print the curated sources")
    args = parser.parse_args()
    if args.command == "list":
        for s in SOURCES:
            print(f"{sound_id(s)}\t{s.package}\t{s.path}\t{s.category}\t{s.group}\t{s.kind}")
        return
    rows = install(args.root.expanduser())
    if args.update_manifest:
        MANIFEST.write_text((args.root.expanduser() / "manifest.json").read_text())
    print(summary(rows))
    print(f"\n{len(rows)} files in {args.root}: e.g. sound_dir={args.root / 'held_out_short'}, split='test'")


if __name__ == "__main__":
    main()
