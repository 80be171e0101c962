//! GRIB2 messages: framing (the sections of every message checked before
//! the `grib` crate sees the bytes), what each submessage holds (parameter,
//! level, reference and valid time, grid, packing, what the planner needs it
//! for) and the decoding of its values into the grid's canonical order.

use std::cell::Cell;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Once;

use chrono::{DateTime, Duration, TimeZone, Utc};
use grib::Code;
use grib::codetables::{CodeTable4_2, Lookup};

use super::check::{MAX_FILE_POINTS, MAX_KEPT_BYTES, SubSections, check_submessage};
use super::geometry::{SourceGrid, read_source_grid};
use super::grid::{GridProblem, Placement};
use super::packing::integer_valued;
use super::{G0, GribError, MAX_POINTS, Need, Var, crate_err, fmt_hpa, one_line, trim_num};
use crate::geo::Bounds;

/// One message (submessage) of a file, as listed by `inspect`.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldInfo {
    /// The crate's (message, submessage) index.
    pub message: (usize, usize),
    pub discipline: u8,
    pub category: Option<u8>,
    pub number: Option<u8>,
    /// Short name (gh, t, r, u, v, ...) or `discipline.category.number`.
    pub short_name: String,
    /// Parameter name from code table 4.2.
    pub parameter: String,
    /// Level, e.g. `500 hPa`, `surface`, `2 m above ground`.
    pub level: String,
    /// Pressure of an isobaric level (hPa).
    pub level_hpa: Option<f64>,
    pub reference_time: Option<DateTime<Utc>>,
    pub valid_time: Option<DateTime<Utc>>,
    /// Grid description, or why it is not usable.
    pub grid: String,
    /// Data representation template, e.g. `5.3`.
    pub packing: String,
    /// What the planner uses it for, if anything.
    pub need: Option<Need>,
    /// `None` if decoding was not attempted, else whether it decoded.
    pub decoded: Option<Result<(), String>>,
}

impl FieldInfo {
    pub fn message_text(&self) -> String {
        format!("{}.{}", self.message.0, self.message.1)
    }
}

/// One message decoded into the canonical grid order.
pub(super) struct Decoded {
    /// The grid the values lie on: the file's grid, or the part of it kept
    /// for a region.
    pub(super) grid: SourceGrid,
    /// The file's grid.
    pub(super) file_grid: SourceGrid,
    /// The values (empty when they were decoded only to be checked).
    pub(super) values: Vec<f32>,
}

/// One submessage as read: what it is, its grid, and its values.
pub(super) struct Raw {
    pub(super) info: FieldInfo,
    pub(super) grid: Result<SourceGrid, GridProblem>,
    /// Decoded values when asked for.
    pub(super) values: Option<Result<Decoded, String>>,
}

impl Raw {
    /// The field as errors name it, e.g. `t at 500 hPa`.
    pub(super) fn field_text(&self) -> String {
        format!("{} at {}", self.info.short_name, self.info.level)
    }

    /// The error for a field on a grid wxplan does not read.
    pub(super) fn unsupported_grid(&self, path: &str) -> Option<GribError> {
        match &self.grid {
            Err(GridProblem::Reduced(n)) => Some(GribError::ReducedGrid {
                path: path.to_string(),
                field: self.field_text(),
                message: self.info.message_text(),
                template: *n,
            }),
            Err(GridProblem::NotLatLon(n, what)) => Some(GribError::UnsupportedGrid {
                path: path.to_string(),
                field: self.field_text(),
                message: self.info.message_text(),
                template: *n,
                grid: what.to_string(),
            }),
            _ => None,
        }
    }

    /// The error for a field whose grid cannot be used, if it cannot.
    pub(super) fn grid_error(&self, path: &str) -> Option<GribError> {
        match &self.grid {
            Err(GridProblem::Bad(why)) => Some(self.bad_field(path, format!("unusable grid: {why}"))),
            _ => self.unsupported_grid(path),
        }
    }

    /// A [`GribError::BadField`] naming this field.
    pub(super) fn bad_field(&self, path: &str, detail: String) -> GribError {
        GribError::BadField {
            path: path.to_string(),
            field: self.field_text(),
            message: self.info.message_text(),
            detail,
        }
    }
}

/// Which messages to decode, and which values to keep.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum DecodeWhat {
    /// Every message, to report which decode; no values are kept.
    All,
    /// The messages the planner needs, keeping their values (the part of
    /// each grid covering the region, when one is given).
    Needed(Option<Bounds>),
}

/// The bytes of a regular file within the GRIB size limit
/// ([`crate::files::read`]). A file with no GRIB message is refused after
/// a scan in pieces of [`SCAN_PIECE`] bytes, before it is read whole, so
/// that saying "not a GRIB file" costs no more memory than one piece.
pub(super) fn read_bytes(path: &Path) -> Result<Vec<u8>, GribError> {
    use crate::files::read::{self, Kind, ReadError};
    let fail = |e: ReadError| match e {
        ReadError::Io { path, message, .. } => GribError::Io { path, message },
        other => GribError::Read(other),
    };
    let (file, len) = read::open(path, Kind::Grib).map_err(fail)?;
    if !holds_a_message(file).map_err(|e| GribError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })? {
        return Err(GribError::NotGrib {
            path: path.display().to_string(),
            len: usize::try_from(len).unwrap_or(usize::MAX),
        });
    }
    read::bytes(path, Kind::Grib).map_err(fail)
}

/// The piece a GRIB file is scanned in for its first message (1 MiB).
pub(super) const SCAN_PIECE: usize = 1 << 20;

/// Whether the file holds "GRIB" followed three bytes on by edition 1 or
/// 2 (what [`first_message`] looks for), read a piece at a time.
fn holds_a_message(mut file: std::fs::File) -> std::io::Result<bool> {
    use std::io::Read;
    // The last 7 bytes of a piece are kept, so a marker across two pieces
    // is found.
    const KEEP: usize = 7;
    let mut buf = vec![0u8; SCAN_PIECE + KEEP];
    let mut kept = 0;
    loop {
        let n = match file.read(&mut buf[kept..]) {
            Ok(0) => return Ok(false),
            Ok(n) => n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
            Err(e) => return Err(e),
        };
        let have = kept + n;
        let piece = &buf[..have];
        let mut from = 0;
        while let Some(p) = find_grib(piece, from) {
            match piece.get(p + 7) {
                Some(1 | 2) => return Ok(true),
                // The edition byte is in the next piece.
                None => break,
                Some(_) => from = p + 1,
            }
        }
        kept = have.min(KEEP);
        buf.copy_within(have - kept..have, 0);
    }
}

/// The smallest length of each section (1..7): its fixed octets.
const MIN_SECTION_LEN: [usize; 8] = [0, 21, 5, 14, 9, 11, 6, 5];

/// One GRIB2 message: where it lies in the bytes and the sections of each of
/// its submessages.
#[derive(Debug)]
pub(super) struct Framed {
    pub(super) start: usize,
    pub(super) end: usize,
    pub(super) subs: Vec<SubSections>,
}

/// Checks the message structure of the bytes (magic, edition, lengths,
/// sections, end marker) and returns the GRIB2 messages' spans.
fn frame_messages(name: &str, bytes: &[u8]) -> Result<Vec<Framed>, GribError> {
    let corrupt = |detail: String| GribError::corrupt(name, detail);
    let Some(first) = first_message(bytes) else {
        return Err(GribError::NotGrib {
            path: name.to_string(),
            len: bytes.len(),
        });
    };
    let mut spans = Vec::new();
    let mut pos = first;
    while let Some(start) = find_grib(bytes, pos) {
        let n = spans.len() + 1;
        let Some(&edition) = bytes.get(start + 7) else {
            if spans.is_empty() {
                return Err(corrupt(format!("the file ends inside message {n}, at byte {start}")));
            }
            break;
        };
        match edition {
            2 => {}
            1 => {
                return Err(GribError::Edition1 { path: name.to_string() });
            }
            // "GRIB" inside trailing bytes that are not a message.
            _ => break,
        }
        let Some(len_bytes) = bytes.get(start + 8..start + 16) else {
            return Err(corrupt(format!("the file ends inside message {n}, at byte {start}")));
        };
        let mut b = [0u8; 8];
        b.copy_from_slice(len_bytes);
        let total = u64::from_be_bytes(b);
        let remain = (bytes.len() - start) as u64;
        if total > remain {
            return Err(corrupt(format!(
                "message {n} at byte {start} declares {total} bytes but only {remain} remain (truncated file?)"
            )));
        }
        let total = total as usize;
        let end = start + total;
        if total < 16 + 4 || &bytes[end - 4..end] != b"7777" {
            return Err(corrupt(format!(
                "message {n} at byte {start} does not end with 7777 after its declared {total} bytes"
            )));
        }
        let subs = walk_sections(name, bytes, n, start, end)?;
        spans.push(Framed { start, end, subs });
        pos = end;
    }
    Ok(spans)
}

/// Where "GRIB" next occurs at or after `from`.
fn find_grib(bytes: &[u8], from: usize) -> Option<usize> {
    bytes
        .get(from..)
        .and_then(|b| b.windows(4).position(|w| w == b"GRIB"))
        .map(|p| p + from)
}

/// Where the first message starts. A message starts with "GRIB", two
/// reserved bytes, the discipline and the edition (1 or 2); "GRIB"
/// anywhere else (in a text file, say) is not one.
fn first_message(bytes: &[u8]) -> Option<usize> {
    let mut from = 0;
    while let Some(p) = find_grib(bytes, from) {
        if matches!(bytes.get(p + 7), Some(1 | 2)) {
            return Some(p);
        }
        from = p + 1;
    }
    None
}

/// The submessages of message `n`, which spans `start..end` of the bytes
/// (its 16-byte indicator and its "7777" included).
fn walk_sections(name: &str, bytes: &[u8], n: usize, start: usize, end: usize) -> Result<Vec<SubSections>, GribError> {
    let corrupt = |detail: String| GribError::corrupt(name, detail);
    // Walk the sections; each section 7 closes a submessage made of the
    // latest sections 3 to 6.
    let mut s = start + 16;
    let mut last = 0u8;
    let mut subs = Vec::new();
    let mut current: [Option<(usize, usize)>; 8] = [None; 8];
    while s < end - 4 {
        let Some(h) = bytes.get(s..s + 5) else {
            return Err(corrupt(format!(
                "message {n}: section header at byte {s} runs past the message end"
            )));
        };
        let len = u32::from_be_bytes([h[0], h[1], h[2], h[3]]) as usize;
        let num = h[4];
        if len < 5 || s + len > end - 4 {
            return Err(corrupt(format!(
                "message {n}: section {num} at byte {s} declares {len} bytes, past the message end at byte {end}"
            )));
        }
        if !(1..=7).contains(&num) {
            return Err(corrupt(format!(
                "message {n}: byte {s} holds section number {num}, expected 1..7"
            )));
        }
        if last == 0 && num != 1 {
            return Err(corrupt(format!("message {n}: the first section is {num}, expected 1")));
        }
        let min = MIN_SECTION_LEN[usize::from(num)];
        if len < min {
            return Err(corrupt(format!(
                "message {n}: section {num} at byte {s} has {len} bytes, fewer than the {min} every section {num} has"
            )));
        }
        current[usize::from(num)] = Some((s, s + len));
        if num == 7 {
            let (Some(s3), Some(s4), Some(s5), Some(s6)) = (current[3], current[4], current[5], current[6]) else {
                return Err(corrupt(format!(
                    "message {n}: section 7 at byte {s} without a grid, product, packing or bitmap section before it"
                )));
            };
            subs.push(SubSections {
                s3,
                s4,
                s5,
                s6,
                s7: (s, s + len),
            });
        }
        last = num;
        s += len;
    }
    if last != 7 {
        return Err(corrupt(format!(
            "message {n}: it ends after section {last}, expected section 7"
        )));
    }
    Ok(subs)
}

/// Reads every message of the bytes; decodes those `what` asks for.
pub(super) fn read_messages(name: &str, bytes: &[u8], what: DecodeWhat) -> Result<(String, Vec<Raw>), GribError> {
    let spans = frame_messages(name, bytes)?;
    // Hand the crate the messages alone (without any bytes around them).
    let contiguous = spans.first().map(|s| s.start) == Some(0)
        && spans.last().map(|s| s.end) == Some(bytes.len())
        && spans.windows(2).all(|w| w[0].end == w[1].start);
    let owned: Vec<u8>;
    let data: &[u8] = if contiguous {
        bytes
    } else {
        owned = spans
            .iter()
            .flat_map(|s| bytes[s.start..s.end].iter().copied())
            .collect();
        &owned
    };
    let subs: Vec<SubSections> = spans.iter().flat_map(|s| s.subs.iter().copied()).collect();
    let at = Cell::new((0usize, 0usize));
    let result = quietly(|| read_messages_inner(name, bytes, &subs, data, what, &at));
    match result {
        Ok(r) => r,
        Err(()) => {
            let (m, s) = at.get();
            Err(GribError::corrupt(
                name,
                format!("the GRIB2 reader failed on malformed data in message {m}.{s}"),
            ))
        }
    }
}

thread_local! {
    /// Set while this thread runs the crate under [`quietly`].
    static QUIET: Cell<bool> = const { Cell::new(false) };
}

/// Runs `f`, turning a panic into `Err(())` without printing it: the panic
/// becomes the one-line corrupt-file error, with no panic message and no
/// backtrace note before it. Panics elsewhere print as before.
fn quietly<T>(f: impl FnOnce() -> T) -> Result<T, ()> {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !QUIET.with(Cell::get) {
                previous(info);
            }
        }));
    });
    let was = QUIET.with(|q| q.replace(true));
    let r = catch_unwind(AssertUnwindSafe(f));
    QUIET.with(|q| q.set(was));
    r.map_err(|_| ())
}

/// One submessage as listed, before decoding.
struct Listed {
    info: FieldInfo,
    grid: Result<(SourceGrid, Placement), GridProblem>,
    want: bool,
    /// What decoding would cost, or why the declared sizes are refused.
    sizes: Result<usize, String>,
}

fn read_messages_inner(
    name: &str,
    bytes: &[u8],
    subs: &[SubSections],
    data: &[u8],
    what: DecodeWhat,
    at: &Cell<(usize, usize)>,
) -> Result<(String, Vec<Raw>), GribError> {
    let corrupt = |detail: String| GribError::corrupt(name, detail);
    let g = grib::from_bytes(data).map_err(|e| corrupt(crate_err(e)))?;
    let mut centre = String::new();
    // First every submessage is listed and its declared sizes checked, so
    // that the file's budget is known before anything is decoded.
    let mut listed = Vec::new();
    for (k, (index, sub)) in g.iter().enumerate() {
        at.set(index);
        if centre.is_empty() {
            centre = centre_name(sub.identification().centre_id());
        }
        let Some(sections) = subs.get(k) else {
            return Err(corrupt(format!(
                "the GRIB2 reader found more submessages than the {} the sections frame",
                subs.len()
            )));
        };
        listed.push(list(&sub, index, what, bytes, sections));
    }
    if listed.len() != subs.len() {
        return Err(corrupt(format!(
            "the GRIB2 reader found {} submessages where the sections frame {}",
            listed.len(),
            subs.len()
        )));
    }
    check_budget(name, &listed, what)?;
    let mut raws = Vec::with_capacity(listed.len());
    for (k, (l, (index, sub))) in listed.into_iter().zip(g.iter()).enumerate() {
        at.set(index);
        let Listed {
            mut info,
            grid,
            want,
            sizes,
        } = l;
        let values = if want {
            // Geopotential (m2 s-2) is stored as geopotential height (gpm).
            let scale = if info.need.is_some() && (info.category, info.number) == (Some(3), Some(4)) {
                1.0 / G0
            } else {
                1.0
            };
            let r = sizes.and_then(|points| decode(sub, points, &grid, scale, what, (bytes, &subs[k])));
            info.decoded = Some(r.as_ref().map(|_| ()).map_err(|e| e.clone()));
            // Values are kept only where a lat/lon grid places them.
            Some(r.and_then(|v| v.ok_or_else(|| "no lat/lon grid".to_string())))
        } else {
            None
        };
        raws.push(Raw {
            info,
            grid: grid.map(|(g, _)| g),
            values,
        });
    }
    if raws.is_empty() {
        return Err(corrupt("no GRIB2 message could be read".into()));
    }
    Ok((centre, raws))
}

/// What one submessage is, its grid, whether to decode it and what that
/// would cost.
fn list<R>(
    sub: &grib::SubMessage<'_, R>,
    index: (usize, usize),
    what: DecodeWhat,
    bytes: &[u8],
    sections: &SubSections,
) -> Listed {
    let discipline = sub.indicator().discipline;
    let ident = sub.identification();
    let rt = ident.ref_time_unchecked();
    let reference_time = Utc
        .with_ymd_and_hms(
            i32::from(rt.year),
            u32::from(rt.month),
            u32::from(rt.day),
            u32::from(rt.hour),
            u32::from(rt.minute),
            u32::from(rt.second),
        )
        .single();
    let pd = sub.prod_def();
    let category = pd.parameter_category();
    let number = pd.parameter_number();
    let tmpl = pd.prod_tmpl_num();
    let surfaces = pd.fixed_surfaces();
    let (surface_type, surface_value) = match &surfaces {
        Some((first, _)) => (Some(first.surface_type), first.value()),
        None => (None, f64::NAN),
    };
    let step = pd.forecast_time().and_then(|ft| {
        let unit = match ft.unit {
            Code::Name(u) => u8::from(u),
            Code::Num(n) => n,
        };
        step_duration(unit, ft.value)
    });
    let valid_time = match (reference_time, step) {
        (Some(r), Some(d)) => r.checked_add_signed(d),
        _ => None,
    };
    let need = classify(discipline, category, number, tmpl, surface_type, surface_value);
    let (short_name, parameter) = names(discipline, category, number);
    let level = level_text(surface_type, surface_value, surfaces.as_ref().map(|s| &s.0));
    let level_hpa = (surface_type == Some(100) && surface_value.is_finite()).then(|| surface_value / 100.0);
    let num_points = sub.grid_def().num_points() as usize;
    let s3 = bytes.get(sections.s3.0..sections.s3.1).unwrap_or(&[]);
    let grid = read_source_grid(sub, num_points, s3);
    let grid_text = match &grid {
        Ok((g, _)) => g.describe(),
        Err(GridProblem::NotLatLon(n, what)) => format!("{what} (template 3.{n}): not supported"),
        Err(GridProblem::Reduced(n)) => {
            format!("reduced grid (template 3.{n}, rows of different lengths): not supported")
        }
        Err(GridProblem::Bad(why)) => format!("unusable grid: {why}"),
    };
    let packing = format!("5.{}", sub.repr_def().repr_tmpl_num());
    let want = match what {
        DecodeWhat::All => true,
        DecodeWhat::Needed(_) => need.is_some() && grid.is_ok(),
    };
    let sizes = if want {
        check_submessage(bytes, sections).map(|d| d.points)
    } else {
        Ok(0)
    };
    let info = FieldInfo {
        message: index,
        discipline,
        category,
        number,
        short_name,
        parameter,
        level,
        level_hpa,
        reference_time,
        valid_time,
        grid: grid_text,
        packing,
        need,
        decoded: None,
    };
    Listed {
        info,
        grid,
        want,
        sizes,
    }
}

/// Refuses a file whose fields to decode declare more points than
/// [`MAX_FILE_POINTS`], or whose kept values would take more than
/// [`MAX_KEPT_BYTES`], before anything is decoded.
fn check_budget(name: &str, listed: &[Listed], what: DecodeWhat) -> Result<(), GribError> {
    let mut points: u64 = 0;
    let mut fields = 0usize;
    let mut kept: u64 = 0;
    for l in listed.iter().filter(|l| l.want) {
        let Ok(p) = l.sizes else { continue };
        points += p as u64;
        fields += 1;
        if let (DecodeWhat::Needed(region), Ok((g, _))) = (what, &l.grid) {
            let n = match region {
                Some(b) => g.crop(b).len(),
                None => p,
            };
            kept += 4 * n as u64;
        }
    }
    let advice = "cut the file to the fields and region needed first, e.g. with wgrib2 `-match` and `-small_grib` or CDO `selname` and `sellonlatbox`";
    if points > MAX_FILE_POINTS {
        return Err(GribError::OverBudget {
            path: name.to_string(),
            detail: format!(
                "its {fields} fields to decode declare {points} grid points together, more than the {MAX_FILE_POINTS} one file may have (a bound against corrupt files); {advice}"
            ),
        });
    }
    if kept > MAX_KEPT_BYTES {
        return Err(GribError::OverBudget {
            path: name.to_string(),
            detail: format!(
                "the values of its {fields} fields to keep take {} MiB, more than the {} MiB one file may keep; {advice}",
                kept.div_ceil(1 << 20),
                MAX_KEPT_BYTES >> 20
            ),
        });
    }
    Ok(())
}

fn step_duration(unit: u8, value: u32) -> Option<Duration> {
    let v = i64::from(value);
    match unit {
        0 => Some(Duration::minutes(v)),
        1 => Some(Duration::hours(v)),
        2 => Some(Duration::days(v)),
        10 => Some(Duration::hours(3 * v)),
        11 => Some(Duration::hours(6 * v)),
        12 => Some(Duration::hours(12 * v)),
        13 => Some(Duration::seconds(v)),
        _ => None,
    }
}

fn classify(
    discipline: u8,
    category: Option<u8>,
    number: Option<u8>,
    tmpl: u16,
    surface_type: Option<u8>,
    value: f64,
) -> Option<Need> {
    // Instantaneous analyses and forecasts, deterministic or ensemble member.
    if !matches!(tmpl, 0 | 1) {
        return None;
    }
    let (c, n, st) = (category?, number?, surface_type?);
    match (discipline, st) {
        (0, 100) => {
            if !(value.is_finite() && value > 0.0) {
                return None;
            }
            let pa = value.round() as i64;
            let var = match (c, n) {
                (0, 0) => Var::T,
                (1, 0) => Var::Q,
                (1, 1) => Var::Rh,
                (2, 2) => Var::U,
                (2, 3) => Var::V,
                (3, 4) | (3, 5) => Var::Gh,
                _ => return None,
            };
            Some(Need::Level(var, pa))
        }
        (0, 1) => match (c, n) {
            (3, 0) => Some(Need::SurfacePressure),
            (3, 4) | (3, 5) => Some(Need::SurfaceHeight),
            _ => None,
        },
        // Land surface products: model terrain height.
        (2, 1) if (c, n) == (0, 7) => Some(Need::SurfaceHeight),
        _ => None,
    }
}

fn names(discipline: u8, category: Option<u8>, number: Option<u8>) -> (String, String) {
    let (Some(c), Some(n)) = (category, number) else {
        return (
            format!("{discipline}.?.?"),
            "unknown (product template not supported)".into(),
        );
    };
    let short = match (discipline, c, n) {
        (0, 0, 0) => "t",
        (0, 1, 0) => "q",
        (0, 1, 1) => "r",
        (0, 2, 2) => "u",
        (0, 2, 3) => "v",
        (0, 2, 8) => "w",
        (0, 2, 10) => "absv",
        (0, 3, 0) => "sp",
        (0, 3, 1) => "prmsl",
        (0, 3, 4) => "z",
        (0, 3, 5) => "gh",
        (2, 0, 7) => "orog",
        _ => "",
    };
    let short = if short.is_empty() {
        format!("{discipline}.{c}.{n}")
    } else {
        short.to_string()
    };
    let long = CodeTable4_2::new(discipline, c).lookup(usize::from(n)).to_string();
    (short, one_line(&long))
}

fn level_text(surface_type: Option<u8>, value: f64, first: Option<&grib::FixedSurface>) -> String {
    match surface_type {
        None => "unknown level".into(),
        Some(100) => format!("{} hPa", fmt_hpa(value.round() as i64)),
        Some(1) => "surface".into(),
        Some(101) => "mean sea level".into(),
        Some(103) => format!("{} m above ground", trim_num(value)),
        Some(102) => format!("{} m above sea level", trim_num(value)),
        Some(t) => {
            let unit = first.and_then(|f| f.unit()).unwrap_or("");
            if value.is_finite() {
                format!("level type {t} = {} {unit}", trim_num(value))
                    .trim_end()
                    .to_string()
            } else {
                format!("level type {t}")
            }
        }
    }
}

fn centre_name(id: u16) -> String {
    let name = match id {
        7 => "NCEP",
        34 => "JMA",
        54 => "CMC",
        74 => "UK Met Office",
        78 => "DWD",
        85 => "Meteo-France",
        98 => "ECMWF",
        _ => "",
    };
    if name.is_empty() {
        format!("centre {id}")
    } else {
        format!("{name} (centre {id})")
    }
}

/// Decodes one message; `Ok(None)` when it decoded but has no usable grid.
/// The values go straight to their place in the canonical order (of the
/// region's part of the grid, when `what` gives a region); with
/// [`DecodeWhat::All`] they are only counted.
fn decode<R: grib::Grib2Read>(
    sub: grib::SubMessage<'_, R>,
    num_points: usize,
    grid: &Result<(SourceGrid, Placement), GridProblem>,
    scale: f64,
    what: DecodeWhat,
    (bytes, sections): (&[u8], &SubSections),
) -> Result<Option<Decoded>, String> {
    if num_points > MAX_POINTS {
        return Err(format!(
            "{num_points} grid points, more than the {MAX_POINTS} supported"
        ));
    }
    let decoder = match integer_valued(bytes, sections) {
        Some(s5) => {
            let part = |(a, b): (usize, usize)| bytes.get(a..b).map(<[u8]>::to_vec).unwrap_or_default();
            grib::Grib2SubmessageDecoder::new(num_points, s5, part(sections.s6), part(sections.s7))
        }
        None => grib::Grib2SubmessageDecoder::from(sub),
    }
    .map_err(crate_err)?;
    let values = decoder.dispatch().map_err(crate_err)?;
    let (lo, hi) = values.size_hint();
    if hi != Some(lo) || lo != num_points {
        return Err(format!("the data hold {lo} values, the grid {num_points} points"));
    }
    let (Ok((g, placement)), DecodeWhat::Needed(region)) = (grid, what) else {
        let n = values.count();
        if n != num_points {
            return Err(format!("decoded {n} values for {num_points} grid points"));
        }
        return Ok(grid.as_ref().ok().map(|(g, _)| Decoded {
            grid: g.clone(),
            file_grid: g.clone(),
            values: Vec::new(),
        }));
    };
    let window = match region {
        Some(b) => g.crop(b),
        None => g.whole(),
    };
    let mut out = vec![f32::NAN; window.len()];
    let mut n = 0usize;
    let mut values = values;
    for (v, (i, j)) in values.by_ref().zip(placement.scan.clone()) {
        n += 1;
        let (jj, ii) = placement.place(i, j);
        if let Some(k) = window.index_of(jj, ii) {
            out[k] = if scale == 1.0 { v } else { (f64::from(v) * scale) as f32 };
        }
    }
    // More values than points: count them all for the message.
    n += values.count();
    if n != num_points {
        return Err(format!("decoded {n} values for {num_points} grid points"));
    }
    Ok(Some(Decoded {
        grid: window.grid,
        file_grid: g.clone(),
        values: out,
    }))
}

#[cfg(test)]
mod tests;
