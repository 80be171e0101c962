//! A small GRIB2 writer for tests and fuzzing: one message per field,
//! regular lat/lon grid (template 3.0), analysis or forecast at a level
//! (template 4.0), simple packing (template 5.0), with or without a bitmap.
//! It writes the octets of WMO's GRIB2 manual one by one, so that a test
//! can then change any single one of them.
//!
//! Included by `tests/grib.rs` and `tests/fuzz.rs` (`#[path]`), so it uses
//! nothing but std.

#![allow(dead_code)]

/// One field to write.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// Discipline (0 meteorological, 2 land surface).
    pub discipline: u8,
    /// Parameter category and number (code table 4.2), e.g. (0, 0) for T.
    pub parameter: (u8, u8),
    /// Type of the first fixed surface (100 isobaric, 1 ground) and its
    /// value (Pa for isobaric).
    pub surface: (u8, u32),
    /// Reference time: year, month, day, hour.
    pub reference: (u16, u8, u8, u8),
    /// Forecast step (hours).
    pub step_h: u32,
    /// Points west to east, south to north.
    pub ni: u32,
    pub nj: u32,
    /// First point (degrees north, east) and spacing (degrees).
    pub lat_s: f64,
    pub lon_w: f64,
    pub dlat: f64,
    pub dlon: f64,
    /// Scanning mode (flag table 3.4): 0x40 = west to east, south to north;
    /// 0x80 east to west. (0x20, columns first, is written as 0x00 would be:
    /// a fuzzing variant, not a correct file.)
    pub scanning: u8,
    /// Values south to north, west to east (NaN = missing, needs a bitmap).
    pub values: Vec<f64>,
    /// Bits a packed value (0 = constant field).
    pub bits: u8,
    /// Write a bitmap (section 6 indicator 0) even if no value is missing.
    pub bitmap: bool,
}

impl Field {
    /// A field of `ni` x `nj` points starting at (lat_s, lon_w), 1 degree
    /// apart, with value `f(i, j)`.
    pub fn grid(
        parameter: (u8, u8),
        level_pa: u32,
        ni: u32,
        nj: u32,
        lat_s: f64,
        lon_w: f64,
        f: impl Fn(u32, u32) -> f64,
    ) -> Field {
        let mut values = Vec::with_capacity((ni * nj) as usize);
        for j in 0..nj {
            for i in 0..ni {
                values.push(f(i, j));
            }
        }
        Field {
            discipline: 0,
            parameter,
            surface: (100, level_pa),
            reference: (2024, 1, 1, 0),
            step_h: 0,
            ni,
            nj,
            lat_s,
            lon_w,
            dlat: 1.0,
            dlon: 1.0,
            scanning: 0x40,
            values,
            bits: 16,
            bitmap: false,
        }
    }
}

/// Sign and magnitude, as GRIB2 writes signed numbers.
fn signed32(x: i64) -> u32 {
    if x < 0 {
        0x8000_0000 | (x.unsigned_abs() as u32 & 0x7fff_ffff)
    } else {
        x as u32 & 0x7fff_ffff
    }
}

fn signed16(x: i32) -> u16 {
    if x < 0 {
        0x8000 | (x.unsigned_abs() as u16 & 0x7fff)
    } else {
        x as u16 & 0x7fff
    }
}

/// Appends a section: its length, its number, its body.
fn section(out: &mut Vec<u8>, num: u8, body: &[u8]) {
    out.extend_from_slice(&((body.len() + 5) as u32).to_be_bytes());
    out.push(num);
    out.extend_from_slice(body);
}

/// Where each section of a written message starts (index = section number).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Offsets {
    pub sections: [usize; 8],
}

/// One GRIB2 message holding the field, and where its sections start.
pub fn message(f: &Field) -> (Vec<u8>, Offsets) {
    let mut offsets = Offsets::default();
    let mut out = Vec::new();
    out.extend_from_slice(b"GRIB");
    out.extend_from_slice(&[0, 0, f.discipline, 2]);
    out.extend_from_slice(&0u64.to_be_bytes());
    // Section 1: identification.
    offsets.sections[1] = out.len();
    let (y, mo, d, h) = f.reference;
    let mut s1 = Vec::new();
    s1.extend_from_slice(&7u16.to_be_bytes()); // centre: NCEP
    s1.extend_from_slice(&0u16.to_be_bytes()); // sub-centre
    s1.extend_from_slice(&[2, 1, 1]); // master and local tables, ref. time = start of forecast
    s1.extend_from_slice(&y.to_be_bytes());
    s1.extend_from_slice(&[mo, d, h, 0, 0, 0, 1]); // min, s, status, type (forecast)
    section(&mut out, 1, &s1);
    // Section 3: grid definition, template 3.0.
    offsets.sections[3] = out.len();
    let mut s3 = Vec::new();
    s3.push(0);
    s3.extend_from_slice(&(f.ni.wrapping_mul(f.nj)).to_be_bytes());
    s3.extend_from_slice(&[0, 0]);
    s3.extend_from_slice(&0u16.to_be_bytes());
    s3.push(6); // spherical earth, 6,371,229 m
    s3.extend_from_slice(&[0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]);
    s3.extend_from_slice(&f.ni.to_be_bytes());
    s3.extend_from_slice(&f.nj.to_be_bytes());
    s3.extend_from_slice(&0u32.to_be_bytes()); // basic angle: micro-degrees
    s3.extend_from_slice(&u32::MAX.to_be_bytes());
    let micro = |deg: f64| (deg * 1e6).round() as i64;
    let north_first = f.scanning & 0x40 == 0;
    let (la1, la2) = if north_first {
        (f.lat_s + f64::from(f.nj.saturating_sub(1)) * f.dlat, f.lat_s)
    } else {
        (f.lat_s, f.lat_s + f64::from(f.nj.saturating_sub(1)) * f.dlat)
    };
    let west_first = f.scanning & 0x80 == 0;
    let lon_e = f.lon_w + f64::from(f.ni.saturating_sub(1)) * f.dlon;
    let (lo1, lo2) = if west_first { (f.lon_w, lon_e) } else { (lon_e, f.lon_w) };
    let (lo1, lo2) = (lo1.rem_euclid(360.0), lo2.rem_euclid(360.0));
    s3.extend_from_slice(&signed32(micro(la1)).to_be_bytes());
    s3.extend_from_slice(&signed32(micro(lo1)).to_be_bytes());
    s3.push(0x30);
    s3.extend_from_slice(&signed32(micro(la2)).to_be_bytes());
    s3.extend_from_slice(&signed32(micro(lo2)).to_be_bytes());
    s3.extend_from_slice(&(micro(f.dlon) as u32).to_be_bytes());
    s3.extend_from_slice(&(micro(f.dlat) as u32).to_be_bytes());
    s3.push(f.scanning);
    section(&mut out, 3, &s3);
    // Section 4: product definition, template 4.0.
    offsets.sections[4] = out.len();
    let mut s4 = Vec::new();
    s4.extend_from_slice(&0u16.to_be_bytes());
    s4.extend_from_slice(&0u16.to_be_bytes());
    s4.extend_from_slice(&[f.parameter.0, f.parameter.1, 2, 0, 96]);
    s4.extend_from_slice(&0u16.to_be_bytes());
    s4.extend_from_slice(&[0, 1]); // cut-off minutes, unit: hour
    s4.extend_from_slice(&f.step_h.to_be_bytes());
    s4.extend_from_slice(&[f.surface.0, 0]);
    s4.extend_from_slice(&f.surface.1.to_be_bytes());
    s4.extend_from_slice(&[255, 0]);
    s4.extend_from_slice(&0u32.to_be_bytes());
    section(&mut out, 4, &s4);
    // Values in the scanning order of the file.
    let (ni, nj) = (f.ni as usize, f.nj as usize);
    let mut scan = Vec::with_capacity(f.values.len());
    for r in 0..nj {
        let j = if north_first { nj - 1 - r } else { r };
        for c in 0..ni {
            let i = if west_first { c } else { ni - 1 - c };
            scan.push(f.values.get(j * ni + i).copied().unwrap_or(f64::NAN));
        }
    }
    let present: Vec<f64> = scan.iter().copied().filter(|v| v.is_finite()).collect();
    let lo = present.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = present.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = if lo.is_finite() { lo } else { 0.0 };
    // Values = (R + X * 2^E) * 10^-D, D = 2 decimals.
    let dec = 2i32;
    let r = (lo * 10f64.powi(dec)).floor();
    let span = ((hi.max(lo) * 10f64.powi(dec)) - r).max(0.0);
    let bits = u32::from(f.bits.min(31));
    let mut e = 0i32;
    if bits > 0 {
        while span / 2f64.powi(e) > f64::from((1u32 << bits) - 1) {
            e += 1;
        }
    }
    // Section 5: data representation, template 5.0.
    offsets.sections[5] = out.len();
    let mut s5 = Vec::new();
    s5.extend_from_slice(&(present.len() as u32).to_be_bytes());
    s5.extend_from_slice(&0u16.to_be_bytes());
    s5.extend_from_slice(&(r as f32).to_be_bytes());
    s5.extend_from_slice(&signed16(e).to_be_bytes());
    s5.extend_from_slice(&signed16(dec).to_be_bytes());
    s5.push(f.bits);
    s5.push(0);
    section(&mut out, 5, &s5);
    // Section 6: bitmap.
    offsets.sections[6] = out.len();
    if f.bitmap || present.len() != scan.len() {
        let mut bm = vec![0u8; scan.len().div_ceil(8)];
        for (k, v) in scan.iter().enumerate() {
            if v.is_finite() {
                bm[k / 8] |= 0x80 >> (k % 8);
            }
        }
        let mut s6 = vec![0];
        s6.extend_from_slice(&bm);
        section(&mut out, 6, &s6);
    } else {
        section(&mut out, 6, &[255]);
    }
    // Section 7: the packed values.
    offsets.sections[7] = out.len();
    let mut packed = Vec::new();
    let (mut acc, mut nacc) = (0u64, 0u32);
    if bits > 0 {
        for v in &present {
            let x = ((v * 10f64.powi(dec) - r) / 2f64.powi(e))
                .round()
                .clamp(0.0, f64::from((1u32 << bits) - 1)) as u64;
            acc = (acc << bits) | x;
            nacc += bits;
            while nacc >= 8 {
                packed.push((acc >> (nacc - 8)) as u8);
                nacc -= 8;
            }
        }
        if nacc > 0 {
            packed.push((acc << (8 - nacc)) as u8);
        }
    }
    section(&mut out, 7, &packed);
    out.extend_from_slice(b"7777");
    let total = out.len() as u64;
    out[8..16].copy_from_slice(&total.to_be_bytes());
    (out, offsets)
}

/// Sets a message's total length (octets 9-16) after its bytes changed.
pub fn fix_total(msg: &mut [u8]) {
    let total = msg.len() as u64;
    msg[8..16].copy_from_slice(&total.to_be_bytes());
}

/// The five quantities on `levels` (hPa) over a small box: a plannable
/// product, as one file of messages.
pub fn product(levels_hpa: &[u32], ni: u32, nj: u32, lat_s: f64, lon_w: f64) -> Vec<u8> {
    let mut out = Vec::new();
    for &p in levels_hpa {
        let pa = p * 100;
        // A standard atmosphere, roughly: height from pressure.
        let gh = 44330.8 * (1.0 - (f64::from(p) / 1013.25).powf(0.190263));
        let t = 288.15 - 0.0065 * gh;
        for (param, f) in [
            (
                (3u8, 5u8),
                Box::new(move |i: u32, j: u32| gh + f64::from(i + j)) as Box<dyn Fn(u32, u32) -> f64>,
            ),
            ((0, 0), Box::new(move |i, _| t + f64::from(i) * 0.1)),
            ((1, 1), Box::new(|i, j| 50.0 + f64::from((i * 7 + j * 3) % 40))),
            ((2, 2), Box::new(|_, j| 5.0 + f64::from(j))),
            ((2, 3), Box::new(|i, _| -3.0 + f64::from(i) * 0.5)),
        ] {
            out.extend(message(&Field::grid(param, pa, ni, nj, lat_s, lon_w, f)).0);
        }
    }
    out
}
