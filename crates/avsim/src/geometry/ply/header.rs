//! The PLY header: format, elements with their properties, comments (among them the two that
//! avsim writes and reads back).

/// Header comment carrying one material: `avsim_material <index> <r> <g> <b> <name>`.
pub(super) const MATERIAL_COMMENT: &str = "avsim_material";
/// Header comment saying the vertex colours were derived from the materials (drop them on load).
pub(super) const DERIVED_COLORS_COMMENT: &str = "avsim_colors_from_materials";

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    pub(super) fn parse(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    /// Size in bytes in a binary file.
    pub(super) fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    /// Factor that maps a colour component of this type to [0, 1].
    pub(super) fn color_scale(self) -> f32 {
        match self {
            Scalar::I8 | Scalar::U8 => 1.0 / 255.0,
            Scalar::I16 | Scalar::U16 => 1.0 / 65535.0,
            Scalar::I32 | Scalar::U32 => 1.0 / u32::MAX as f32,
            Scalar::F32 | Scalar::F64 => 1.0,
        }
    }
}

#[derive(Clone, Copy, Debug)]
pub(super) enum PropertyKind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
pub(super) struct Property {
    pub(super) name: String,
    pub(super) kind: PropertyKind,
}

#[derive(Debug)]
pub(super) struct Element {
    pub(super) name: String,
    pub(super) count: u64,
    pub(super) properties: Vec<Property>,
}

impl Element {
    /// The fewest bytes one row can take: binary sizes (a list's count only), or in ASCII one
    /// character plus a separator per property.
    pub(super) fn min_row_bytes(&self, ascii: bool) -> u64 {
        self.properties
            .iter()
            .map(|p| match (ascii, p.kind) {
                (true, _) => 2,
                (false, PropertyKind::Scalar(t)) => t.size() as u64,
                (false, PropertyKind::List { count, .. }) => count.size() as u64,
            })
            .sum()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

pub(super) struct Header {
    pub(super) encoding: Encoding,
    pub(super) elements: Vec<Element>,
    pub(super) comments: Vec<String>,
    /// Byte offset of the first byte after `end_header`.
    pub(super) body_offset: usize,
}

pub(super) fn parse_header(bytes: &[u8]) -> std::result::Result<Header, String> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    let mut comments = Vec::new();
    loop {
        let rest = bytes.get(pos..).unwrap_or(&[]);
        let Some(newline) = rest.iter().position(|&b| b == b'\n') else {
            return Err(if line_no == 0 && !bytes.starts_with(b"ply") {
                "the file does not start with 'ply'".into()
            } else {
                "no 'end_header' line (truncated file?)".into()
            });
        };
        let line = String::from_utf8_lossy(rest.get(..newline).unwrap_or(&[])).trim().to_string();
        pos += newline + 1;
        line_no += 1;
        if line_no == 1 {
            if line != "ply" {
                return Err("the file does not start with 'ply'".into());
            }
            continue;
        }
        let at = |m: String| format!("line {line_no}: {m}");
        let mut tokens = line.split_ascii_whitespace();
        match tokens.next() {
            None => {}
            Some("comment") | Some("obj_info") => {
                comments.push(line.split_once(' ').map(|(_, c)| c.trim()).unwrap_or("").to_string())
            }
            Some("format") => {
                encoding = Some(match tokens.next() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Binary { big_endian: false },
                    Some("binary_big_endian") => Encoding::Binary { big_endian: true },
                    other => return Err(at(format!("unknown format '{}'", other.unwrap_or("")))),
                })
            }
            Some("element") => {
                let (Some(name), Some(count)) = (tokens.next(), tokens.next()) else {
                    return Err(at(format!("'{line}' should be 'element <name> <count>'")));
                };
                let count = count.parse().map_err(|_| at(format!("element count '{count}' is not a count")))?;
                elements.push(Element { name: name.to_string(), count, properties: Vec::new() });
            }
            Some("property") => {
                let Some(element) = elements.last_mut() else {
                    return Err(at("property before any element".into()));
                };
                let scalar = |t: Option<&str>| {
                    let t = t.unwrap_or("");
                    Scalar::parse(t).ok_or_else(|| at(format!("unknown property type '{t}'")))
                };
                let first = tokens.next();
                let kind = if first == Some("list") {
                    let count = scalar(tokens.next())?;
                    if matches!(count, Scalar::F32 | Scalar::F64) {
                        return Err(at("a list count must have an integer type".into()));
                    }
                    PropertyKind::List { count, item: scalar(tokens.next())? }
                } else {
                    PropertyKind::Scalar(scalar(first)?)
                };
                let Some(name) = tokens.next() else {
                    return Err(at(format!("property '{line}' has no name")));
                };
                element.properties.push(Property { name: name.to_string(), kind });
            }
            Some("end_header") => break,
            Some(other) => return Err(at(format!("unknown header keyword '{other}'"))),
        }
    }
    let encoding = encoding.ok_or("no 'format' line")?;
    Ok(Header { encoding, elements, comments, body_offset: pos })
}
