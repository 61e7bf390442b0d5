//! The fields of top-level 1×1 structs in a MATLAB v5 `.mat` file, which
//! the `matfile` crate leaves out: a small walker over the data elements
//! (MATLAB's "MAT-File Format", v5: tags, `miCOMPRESSED` zlib streams,
//! `miMATRIX` with array flags, dimensions, name, and for a struct the
//! field-name length, the names and one `miMATRIX` per field). Only real
//! numeric vectors are returned; anything else is skipped.

use std::io::Read;

const MI_MATRIX: u32 = 14;
const MI_COMPRESSED: u32 = 15;
const CLASS_STRUCT: u32 = 2;

struct Reader<'a> {
    b: &'a [u8],
    little: bool,
}

impl Reader<'_> {
    fn u32(&self, at: usize) -> Option<u32> {
        let s: [u8; 4] = self.b.get(at..at + 4)?.try_into().ok()?;
        Some(if self.little {
            u32::from_le_bytes(s)
        } else {
            u32::from_be_bytes(s)
        })
    }

    /// The element at `at`: (type, data range, offset of the next element).
    fn element(&self, at: usize) -> Option<(u32, std::ops::Range<usize>, usize)> {
        let w = self.u32(at)?;
        if w >> 16 != 0 {
            let n = (w >> 16) as usize;
            if n > 4 {
                return None;
            }
            return Some((w & 0xffff, at + 4..at + 4 + n, at + 8));
        }
        let n = self.u32(at + 4)? as usize;
        let start = at + 8;
        let end = start.checked_add(n)?;
        if end > self.b.len() {
            return None;
        }
        let next = if w == MI_COMPRESSED {
            end
        } else {
            start + n.div_ceil(8) * 8
        };
        Some((w, start..end, next))
    }

    /// Numbers of an element of type `ty` over `r`.
    fn numbers(&self, ty: u32, r: std::ops::Range<usize>) -> Option<Vec<f64>> {
        let d = self.b.get(r)?;
        let l = self.little;
        macro_rules! read {
            ($t:ty, $n:expr) => {
                d.chunks_exact($n)
                    .map(|c| {
                        let a: [u8; $n] = c.try_into().unwrap_or([0; $n]);
                        (if l {
                            <$t>::from_le_bytes(a)
                        } else {
                            <$t>::from_be_bytes(a)
                        }) as f64
                    })
                    .collect()
            };
        }
        Some(match ty {
            1 => d.iter().map(|&x| x as i8 as f64).collect(),
            2 => d.iter().map(|&x| x as f64).collect(),
            3 => read!(i16, 2),
            4 => read!(u16, 2),
            5 => read!(i32, 4),
            6 => read!(u32, 4),
            7 => read!(f32, 4),
            9 => read!(f64, 8),
            12 => read!(i64, 8),
            13 => read!(u64, 8),
            _ => return None,
        })
    }
}

/// A parsed matrix: its name, class, whether complex, dimensions, and the
/// offset after its name sub-element.
fn matrix_head(
    r: &Reader<'_>,
    body: std::ops::Range<usize>,
) -> Option<(String, u32, bool, Vec<usize>, usize)> {
    let (_, flags, next) = r.element(body.start)?;
    let w = r.u32(flags.start)?;
    let (class, complex) = (w & 0xff, w & 0x0800 != 0);
    let (_, dims, next) = r.element(next)?;
    let dims: Vec<usize> = r.numbers(5, dims)?.iter().map(|&x| x as usize).collect();
    let (_, name, next) = r.element(next)?;
    let name = String::from_utf8_lossy(r.b.get(name)?)
        .trim_end_matches('\0')
        .to_string();
    (next <= body.end).then_some((name, class, complex, dims, next))
}

/// A real numeric vector in the matrix at `body`, or `None`.
fn vector(r: &Reader<'_>, body: std::ops::Range<usize>) -> Option<Vec<f64>> {
    let (_, class, complex, dims, next) = matrix_head(r, body)?;
    if complex || !(6..=15).contains(&class) || dims.iter().filter(|&&d| d != 1).count() > 1 {
        return None;
    }
    let (ty, data, _) = r.element(next)?;
    r.numbers(ty, data)
}

/// `(field, struct.field, values)` for every real numeric vector field of
/// every top-level 1×1 struct of the file (`bytes`: the whole file).
pub(crate) fn fields(bytes: &[u8]) -> Vec<(String, String, Vec<f64>)> {
    let mut out = Vec::new();
    if bytes.len() < 128 {
        return out;
    }
    let little = &bytes[126..128] == b"IM";
    let mut at = 128;
    let top = Reader { b: bytes, little };
    while let Some((ty, data, next)) = top.element(at) {
        if ty == MI_COMPRESSED {
            let mut buf = Vec::new();
            let ok = libflate::zlib::Decoder::new(&bytes[data])
                .and_then(|mut d| d.read_to_end(&mut buf))
                .is_ok();
            if ok {
                let inner = Reader { b: &buf, little };
                if let Some((MI_MATRIX, body, _)) = inner.element(0) {
                    struct_fields(&inner, body, &mut out);
                }
            }
        } else if ty == MI_MATRIX {
            struct_fields(&top, data, &mut out);
        }
        if next <= at {
            break;
        }
        at = next;
    }
    out
}

fn struct_fields(
    r: &Reader<'_>,
    body: std::ops::Range<usize>,
    out: &mut Vec<(String, String, Vec<f64>)>,
) {
    let Some((sname, class, _, dims, next)) = matrix_head(r, body.clone()) else {
        return;
    };
    if class != CLASS_STRUCT || dims.iter().product::<usize>() != 1 {
        return;
    }
    let Some((_, len, next)) = r.element(next) else {
        return;
    };
    let Some(len) = r.numbers(5, len).and_then(|v| v.first().copied()) else {
        return;
    };
    let len = len as usize;
    let Some((_, names, mut at)) = r.element(next) else {
        return;
    };
    if len == 0 {
        return;
    }
    let Some(raw) = r.b.get(names) else { return };
    for chunk in raw.chunks(len) {
        let field = String::from_utf8_lossy(chunk)
            .trim_end_matches('\0')
            .to_string();
        let Some((ty, data, next)) = r.element(at) else {
            return;
        };
        if ty == MI_MATRIX
            && let Some(v) = vector(r, data)
        {
            out.push((field.clone(), format!("{sname}.{field}"), v));
        }
        if next > body.end || next <= at {
            return;
        }
        at = next;
    }
}
