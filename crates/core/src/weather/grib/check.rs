//! Every size a GRIB2 submessage declares, checked against the bytes it has
//! before the `grib` crate allocates or decodes anything, and the budget of a
//! whole file.
//!
//! The crate trusts the file: it sizes buffers from the number of points of
//! section 3, the number of values of section 5, the group lengths of complex
//! packing (the "true length of the last group", octets 43-46 of section 5,
//! is used as it stands), the run lengths of template 5.200 and the image
//! size inside a JPEG 2000 or PNG stream. A bit flip in any of them asked for
//! gigabytes. Here each is read from the raw sections and checked against
//! the others and against the data present:
//!
//! - points (section 3) at most [`MAX_POINTS`](super::MAX_POINTS); values
//!   (section 5) at most the points, and equal to them without a bitmap or to
//!   the bitmap's present points with one (section 6 long enough for every
//!   point);
//! - simple packing: the bits the values need are in section 7;
//! - complex packing (5.2, 5.3): at least one group and no more groups than
//!   values, the group descriptors inside section 7, the group lengths adding
//!   up to the values exactly, the packed groups inside section 7;
//! - JPEG 2000 (5.40) and PNG (5.41): the image holds one sample per value
//!   (one component, at most 65,535 tiles);
//! - run length (5.200): the runs add up to the values exactly.
//!
//! The budget of a file bounds the work a small file can ask for: the points
//! decoded in one file ([`MAX_FILE_POINTS`]) and the bytes of decoded values
//! kept in memory ([`MAX_KEPT_BYTES`]), both checked before the first field
//! is decoded.

use super::MAX_POINTS;

/// Most grid points decoded from one file, all fields together (a whole
/// 0.25 degree GFS file has about 770 M); a file declaring more is refused
/// before anything is decoded.
pub const MAX_FILE_POINTS: u64 = 1_000_000_000;

/// Most bytes of decoded values one file may keep in memory (4 bytes a
/// point, after cropping to the mission's region): 1 GiB.
pub const MAX_KEPT_BYTES: u64 = 1 << 30;

/// Most tiles of a JPEG 2000 image (the standard's tile index is 16 bits).
const MAX_J2K_TILES: u64 = 65_535;

/// The byte ranges of one submessage's sections 3 to 7 (headers included).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct SubSections {
    pub(super) s3: (usize, usize),
    pub(super) s4: (usize, usize),
    pub(super) s5: (usize, usize),
    pub(super) s6: (usize, usize),
    pub(super) s7: (usize, usize),
}

/// What a submessage declares, once checked.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct Declared {
    /// Grid points (section 3).
    pub(super) points: usize,
}

fn u16_at(b: &[u8], at: usize) -> u64 {
    b.get(at..at + 2)
        .map(|x| u64::from(u16::from_be_bytes([x[0], x[1]])))
        .unwrap_or(0)
}

fn u32_at(b: &[u8], at: usize) -> u64 {
    b.get(at..at + 4)
        .map(|x| u64::from(u32::from_be_bytes([x[0], x[1], x[2], x[3]])))
        .unwrap_or(0)
}

fn u8_at(b: &[u8], at: usize) -> u64 {
    b.get(at).copied().map(u64::from).unwrap_or(0)
}

/// Bytes holding `n` values of `bits` bits each.
fn octets(n: u64, bits: u64) -> u64 {
    n.saturating_mul(bits).div_ceil(8)
}

/// Reads unsigned big-endian bit fields from a byte slice.
struct Bits<'a> {
    bytes: &'a [u8],
    pos: u64,
}

impl Bits<'_> {
    /// The next `n` bits (n <= 32) as a number; zeros past the end.
    fn take(&mut self, n: u64) -> u64 {
        let mut v = 0u64;
        for _ in 0..n {
            let byte = self.bytes.get((self.pos / 8) as usize).copied().unwrap_or(0);
            let bit = (byte >> (7 - (self.pos % 8))) & 1;
            v = (v << 1) | u64::from(bit);
            self.pos += 1;
        }
        v
    }
}

/// The bytes of `range` within `bytes` (empty when out of range; the
/// framing guarantees it is not).
fn slice(bytes: &[u8], range: (usize, usize)) -> &[u8] {
    bytes.get(range.0..range.1).unwrap_or(&[])
}

/// Checks what a submessage declares against its bytes; the error is the
/// detail of the message, in plain words.
pub(super) fn check_submessage(bytes: &[u8], sub: &SubSections) -> Result<Declared, String> {
    let s3 = slice(bytes, sub.s3);
    let s5 = slice(bytes, sub.s5);
    let s6 = slice(bytes, sub.s6);
    let s7 = slice(bytes, sub.s7);
    let points = u32_at(s3, 6);
    if points > MAX_POINTS as u64 {
        return Err(format!(
            "section 3 declares {points} grid points, more than the {MAX_POINTS} one field may have"
        ));
    }
    let values = u32_at(s5, 5);
    let template = u16_at(s5, 9);
    if values > points {
        return Err(format!(
            "section 5 declares {values} packed values for a grid of {points} points"
        ));
    }
    check_bitmap(s6, points, values)?;
    let data = s7.get(5..).unwrap_or(&[]);
    match template {
        0 => check_simple(s5, data, values)?,
        2 | 3 => check_complex(s5, data, values, template == 3)?,
        40 => check_jpeg2000(s5, data, values)?,
        41 => check_png(s5, data, values)?,
        200 => check_run_length(s5, data, values)?,
        // CCSDS (5.42) sizes its output by the values, checked above; other
        // templates are refused by the crate without decoding.
        _ => {}
    }
    Ok(Declared {
        points: points as usize,
    })
}

/// Section 6 against the points and values.
fn check_bitmap(s6: &[u8], points: u64, values: u64) -> Result<(), String> {
    match u8_at(s6, 5) {
        0 => {
            let have = s6.len().saturating_sub(6) as u64;
            let need = points.div_ceil(8);
            if have < need {
                return Err(format!(
                    "the bitmap (section 6) holds {} bits, fewer than the grid's {points} points",
                    have * 8
                ));
            }
            let full = (points / 8) as usize;
            let bits = &s6[6..];
            let mut present: u64 = bits[..full].iter().map(|b| u64::from(b.count_ones())).sum();
            let rest = points % 8;
            if rest != 0 {
                present += u64::from((bits[full] >> (8 - rest)).count_ones());
            }
            if present != values {
                return Err(format!(
                    "the bitmap (section 6) marks {present} of the {points} grid points present, but section 5 declares {values} packed values"
                ));
            }
        }
        255 if values != points => {
            return Err(format!(
                "section 5 declares {values} packed values for {points} grid points and there is no bitmap (section 6) to say which are missing"
            ));
        }
        // 254 (a bitmap defined earlier) and the predefined bitmaps are
        // refused by the crate without decoding.
        _ => {}
    }
    Ok(())
}

/// Simple packing (5.0): the values' bits are present.
fn check_simple(s5: &[u8], data: &[u8], values: u64) -> Result<(), String> {
    let bits = u8_at(s5, 19);
    if bits > 32 {
        return Err(format!("section 5 declares {bits} bits a value, at most 32 supported"));
    }
    let need = octets(values, bits);
    if need > data.len() as u64 {
        return Err(format!(
            "{values} values of {bits} bits need {need} bytes of data, section 7 holds {}",
            data.len()
        ));
    }
    Ok(())
}

/// Complex packing (5.2) and with spatial differencing (5.3): the groups
/// add up to the values and lie within section 7.
fn check_complex(s5: &[u8], data: &[u8], values: u64, spatial: bool) -> Result<(), String> {
    let need_len = if spatial { 49 } else { 47 };
    if s5.len() < need_len {
        return Err(format!(
            "section 5 has {} bytes, fewer than the {need_len} of template 5.{}",
            s5.len(),
            if spatial { 3 } else { 2 }
        ));
    }
    let ref_bits = u8_at(s5, 19);
    let groups = u32_at(s5, 31);
    let width_ref = u8_at(s5, 35);
    let width_bits = u8_at(s5, 36);
    let len_ref = u32_at(s5, 37);
    let len_inc = u8_at(s5, 41);
    let last_len = u32_at(s5, 42);
    let len_bits = u8_at(s5, 46);
    for (what, bits) in [
        ("group reference", ref_bits),
        ("group width", width_bits),
        ("group length", len_bits),
    ] {
        if bits > 32 {
            return Err(format!("section 5 declares {bits} bits a {what}, at most 32 supported"));
        }
    }
    if groups == 0 || groups > values {
        return Err(format!(
            "section 5 declares {groups} groups for {values} packed values (expected 1 to {values})"
        ));
    }
    let extra = if spatial {
        let order = u8_at(s5, 47);
        let size = u8_at(s5, 48);
        if !(order == 1 || order == 2) {
            return Err(format!(
                "section 5 declares spatial differencing of order {order}, expected 1 or 2"
            ));
        }
        (order + 1) * size
    } else {
        0
    };
    let refs_end = extra + octets(groups, ref_bits);
    let widths_end = refs_end + octets(groups, width_bits);
    let lens_end = widths_end + octets(groups, len_bits);
    if lens_end > data.len() as u64 {
        return Err(format!(
            "the descriptors of {groups} groups need {lens_end} bytes, section 7 holds {}",
            data.len()
        ));
    }
    let mut widths = Bits {
        bytes: &data[refs_end as usize..widths_end as usize],
        pos: 0,
    };
    let mut lens = Bits {
        bytes: &data[widths_end as usize..lens_end as usize],
        pos: 0,
    };
    let mut total: u64 = 0;
    let mut data_bits: u64 = 0;
    for g in 0..groups {
        let width = width_ref + widths.take(width_bits);
        let len = if g + 1 == groups {
            last_len
        } else {
            len_ref.saturating_add(len_inc.saturating_mul(lens.take(len_bits)))
        };
        total = total.saturating_add(len);
        if total > values {
            return Err(if g + 1 == groups {
                format!(
                    "the group lengths add up to {total} values (the last group declares {last_len}, section 5 octets 43-46), but section 5 declares {values} packed values"
                )
            } else {
                format!(
                    "the lengths of the first {} groups add up to {total} values, more than the {values} packed values section 5 declares",
                    g + 1
                )
            });
        }
        data_bits = data_bits.saturating_add(width.saturating_mul(len));
    }
    if total != values {
        return Err(format!(
            "the group lengths add up to {total} values (the last group declares {last_len}, section 5 octets 43-46), but section 5 declares {values} packed values"
        ));
    }
    let have = data.len() as u64 - lens_end;
    if data_bits.div_ceil(8) > have {
        return Err(format!(
            "the packed groups need {} bytes, section 7 holds {have} after the group descriptors",
            data_bits.div_ceil(8)
        ));
    }
    Ok(())
}

/// JPEG 2000 (5.40): one component of one sample per value.
fn check_jpeg2000(s5: &[u8], data: &[u8], values: u64) -> Result<(), String> {
    if u8_at(s5, 19) == 0 {
        // A constant field: no image is read.
        return Ok(());
    }
    let cs = codestream(data).ok_or("section 7 does not hold a JPEG 2000 code stream")?;
    // SOC (FF4F), then SIZ (FF51): Lsiz, Rsiz, Xsiz, Ysiz, XOsiz, YOsiz,
    // XTsiz, YTsiz, XTOsiz, YTOsiz, Csiz.
    if cs.len() < 42 || cs[0..4] != [0xff, 0x4f, 0xff, 0x51] {
        return Err("the JPEG 2000 code stream does not start with its size marker (SOC, SIZ)".into());
    }
    let siz = &cs[4..];
    let (x, y) = (u32_at(siz, 4), u32_at(siz, 8));
    let (xo, yo) = (u32_at(siz, 12), u32_at(siz, 16));
    let (xt, yt) = (u32_at(siz, 20), u32_at(siz, 24));
    let (xto, yto) = (u32_at(siz, 28), u32_at(siz, 32));
    let components = u16_at(siz, 36);
    if xo >= x || yo >= y || xt == 0 || yt == 0 || xto > xo || yto > yo {
        return Err(format!(
            "the JPEG 2000 image declares an empty or inconsistent size ({x} x {y}, offset {xo}, {yo}, tiles {xt} x {yt})"
        ));
    }
    let (w, h) = (x - xo, y - yo);
    if components != 1 {
        return Err(format!("the JPEG 2000 image has {components} components, expected 1"));
    }
    if w * h != values {
        return Err(format!(
            "the JPEG 2000 image is {w} x {h} = {} samples, but section 5 declares {values} packed values",
            w * h
        ));
    }
    let tiles = (x - xto).div_ceil(xt) * (y - yto).div_ceil(yt);
    if tiles > MAX_J2K_TILES {
        return Err(format!(
            "the JPEG 2000 image declares {tiles} tiles, more than the standard's {MAX_J2K_TILES}"
        ));
    }
    Ok(())
}

/// The code stream of a JPEG 2000 payload: the payload itself, or the
/// content of the `jp2c` box of a JP2 file.
fn codestream(data: &[u8]) -> Option<&[u8]> {
    if data.starts_with(&[0xff, 0x4f]) {
        return Some(data);
    }
    let mut at = 0usize;
    while at + 8 <= data.len() {
        let len = u32_at(data, at);
        let kind = &data[at + 4..at + 8];
        let (head, size) = match len {
            0 => (8u64, (data.len() - at) as u64),
            1 => (
                16,
                data.get(at + 8..at + 16).map(|b| {
                    let mut x = [0u8; 8];
                    x.copy_from_slice(b);
                    u64::from_be_bytes(x)
                })?,
            ),
            n => (8, n),
        };
        if size < head || at as u64 + size > data.len() as u64 {
            return None;
        }
        if kind == b"jp2c" {
            return data.get(at + head as usize..at + size as usize);
        }
        at += size as usize;
    }
    None
}

/// PNG (5.41): one pixel per value.
fn check_png(s5: &[u8], data: &[u8], values: u64) -> Result<(), String> {
    if u8_at(s5, 19) == 0 {
        return Ok(());
    }
    const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    if data.len() < 24 || data[..8] != SIGNATURE || &data[12..16] != b"IHDR" {
        return Err("section 7 does not hold a PNG image".into());
    }
    let (w, h) = (u32_at(data, 16), u32_at(data, 20));
    if w * h != values {
        return Err(format!(
            "the PNG image is {w} x {h} = {} pixels, but section 5 declares {values} packed values",
            w * h
        ));
    }
    Ok(())
}

/// Run length packing (5.200): the runs add up to the values.
fn check_run_length(s5: &[u8], data: &[u8], values: u64) -> Result<(), String> {
    let bits = u8_at(s5, 11);
    let max_val = u16_at(s5, 12);
    if !(1..=16).contains(&bits) {
        return Err(format!(
            "section 5 declares {bits} bits a run-length value, expected 1 to 16"
        ));
    }
    let base = max_val + 1;
    let span = 1u64 << bits;
    if base >= span {
        return Err(format!(
            "section 5 declares a largest level {max_val} that leaves no run-length codes in {bits} bits"
        ));
    }
    let lngu = span - base;
    let mut reader = Bits { bytes: data, pos: 0 };
    let count = data.len() as u64 * 8 / bits;
    let mut total: u64 = 0;
    let mut exp: u64 = 1;
    let mut seen = false;
    for _ in 0..count {
        let v = reader.take(bits);
        if v < base {
            total += 1;
            seen = true;
            exp = 1;
        } else {
            if !seen {
                return Err("the run-length data start with a run, not a level".into());
            }
            total = total.saturating_add((v - base).saturating_mul(exp));
            exp = exp.saturating_mul(lngu);
        }
        if total > values {
            return Err(format!(
                "the run-length data expand to more than the {values} packed values section 5 declares"
            ));
        }
    }
    if total != values {
        return Err(format!(
            "the run-length data expand to {total} values, but section 5 declares {values} packed values"
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits_read_big_endian_fields() {
        let mut b = Bits {
            bytes: &[0b1010_1100, 0b0101_0000],
            pos: 0,
        };
        assert_eq!(b.take(3), 0b101);
        assert_eq!(b.take(5), 0b01100);
        assert_eq!(b.take(4), 0b0101);
        // Past the end: zeros.
        assert_eq!(b.take(8), 0);
    }

    #[test]
    fn octets_round_up() {
        assert_eq!(octets(3, 3), 2);
        assert_eq!(octets(8, 1), 1);
        assert_eq!(octets(0, 12), 0);
        assert_eq!(octets(u64::MAX, 32), u64::MAX.div_ceil(8));
    }

    #[test]
    fn a_jp2_box_holds_the_code_stream() {
        let mut jp2 = Vec::new();
        jp2.extend_from_slice(&12u32.to_be_bytes());
        jp2.extend_from_slice(b"jP  \r\n\x87\n");
        jp2.extend_from_slice(&12u32.to_be_bytes());
        jp2.extend_from_slice(b"jp2c\xff\x4f\xff\x51");
        assert_eq!(codestream(&jp2), Some(&[0xff, 0x4f, 0xff, 0x51][..]));
        assert_eq!(codestream(b"nothing here"), None);
    }
}
