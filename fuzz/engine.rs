//! A small mutation fuzzer for the test harness (`tests/fuzz.rs`): a
//! seeded generator, byte and text mutations, a corpus that keeps the
//! inputs a parser accepted (so later mutations start deeper in the
//! format), a counting allocator that refuses any single allocation over
//! [`ALLOC_LIMIT`] and records the largest, and a runner that times each
//! input. It is not coverage-guided: no instrumentation runs on stable here
//! without rebuilding every crate (see `fuzz/README.md`).
//!
//! Reproducible: input `i` of a campaign depends only on the seed, the
//! corpus so far and `i`; a failure prints the seed and the index and saves
//! the input under `target/fuzz-failures/`.

#![allow(dead_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Largest single allocation allowed while fuzzing: 1 GiB.
pub const ALLOC_LIMIT: usize = 1 << 30;

/// Largest input kept in the corpus.
pub const CORPUS_MAX_LEN: usize = 64 << 10;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
/// The campaign input being run (for the over-limit report).
static CURRENT: AtomicUsize = AtomicUsize::new(usize::MAX);

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

/// Counts live bytes and the largest allocation, and refuses (returns null
/// for, which aborts the process with Rust's allocation-failure message)
/// any single allocation over [`ALLOC_LIMIT`].
pub struct Counting;

fn over_limit(size: usize) {
    // No allocation here: format into a stack buffer, write(2) it.
    let mut buf = [0u8; 128];
    let mut n = 0;
    for &b in b"fuzz: an allocation of " {
        buf[n] = b;
        n += 1;
    }
    n += itoa(size, &mut buf[n..]);
    for &b in b" bytes (over 1 GiB) while running input #" {
        buf[n] = b;
        n += 1;
    }
    n += itoa(CURRENT.load(Ordering::Relaxed), &mut buf[n..]);
    buf[n] = b'\n';
    n += 1;
    // SAFETY: buf holds n initialised bytes; fd 2 is stderr.
    unsafe {
        libc::write(2, buf.as_ptr().cast(), n);
    }
}

fn itoa(mut x: usize, out: &mut [u8]) -> usize {
    let mut tmp = [0u8; 20];
    let mut k = 0;
    loop {
        tmp[k] = b'0' + (x % 10) as u8;
        k += 1;
        x /= 10;
        if x == 0 {
            break;
        }
    }
    for i in 0..k {
        out[i] = tmp[k - 1 - i];
    }
    k
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let size = layout.size();
        if size > ALLOC_LIMIT {
            over_limit(size);
            return std::ptr::null_mut();
        }
        let _ = LARGEST.try_with(|l| {
            if size > l.get() {
                l.set(size);
            }
        });
        let live = LIVE.fetch_add(size, Ordering::Relaxed) + size;
        PEAK.fetch_max(live, Ordering::Relaxed);
        // SAFETY: forwarded to the system allocator with the same layout.
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
        // SAFETY: ptr came from System.alloc with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > ALLOC_LIMIT {
            over_limit(new_size);
            return std::ptr::null_mut();
        }
        let _ = LARGEST.try_with(|l| {
            if new_size > l.get() {
                l.set(new_size);
            }
        });
        if new_size >= layout.size() {
            let live = LIVE.fetch_add(new_size - layout.size(), Ordering::Relaxed) + new_size - layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        } else {
            LIVE.fetch_sub(layout.size() - new_size, Ordering::Relaxed);
        }
        // SAFETY: forwarded to the system allocator.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

/// The largest allocation this thread made since the last call (and resets).
pub fn take_largest() -> usize {
    LARGEST.with(|l| l.replace(0))
}

/// The peak of live heap bytes of the whole process so far.
pub fn peak_live() -> usize {
    PEAK.load(Ordering::Relaxed)
}

/// SplitMix64: small, fast, reproducible.
#[derive(Clone)]
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }

    pub fn chance(&mut self, one_in: usize) -> bool {
        self.below(one_in) == 0
    }

    pub fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
}

/// Integers that break size arithmetic.
pub const INTERESTING: [u64; 22] = [
    0,
    1,
    2,
    7,
    8,
    127,
    128,
    255,
    256,
    0x7fff,
    0xffff,
    0x1_0000,
    5477 * 5477,
    30_000_001,
    0x1000_0000,
    0x4000_0000,
    0x7fff_ffff,
    0x8000_0000,
    0xffff_ffff,
    0x1_0000_0000,
    0x7fff_ffff_ffff_ffff,
    u64::MAX,
];

/// Numbers, as text, that break parsers and range checks.
pub const NUMBERS: [&str; 24] = [
    "0",
    "-0",
    "1",
    "-1",
    "1e308",
    "-1e308",
    "1e-20",
    "1e19",
    "-1e20",
    "1e20",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "0.0000001",
    "2000",
    "2001",
    "1000000000",
    "4294967296",
    "1_000",
    "0x10",
    "99999999999999999999999999",
];

/// Strings that break messages and terminals.
pub const STRINGS: [&str; 10] = [
    "",
    "\\u001b[31mred\\u001b[0m",
    "\\u0000",
    "\\r\\n",
    "é🙂",
    "\\u007f",
    "a\\tb",
    "../../etc/passwd",
    "/dev/zero",
    "\\\\",
];

/// One byte-level mutation of `b` (the corpus gives splice material).
pub fn mutate_bytes(rng: &mut Rng, b: &mut Vec<u8>, corpus: &[Vec<u8>]) {
    let n = b.len();
    match rng.below(11) {
        0 if n > 0 => {
            let at = rng.below(n);
            b[at] ^= 1 << rng.below(8);
        }
        1 if n > 0 => {
            let at = rng.below(n);
            b[at] = *rng.pick(&[0u8, 1, 0x7f, 0x80, 0xff, b'\n', b'"', b'[', b'=', b'#']);
        }
        2 if n > 0 => {
            // An interesting integer written big-endian over 1, 2, 4 or 8 bytes.
            let w = *rng.pick(&[1usize, 2, 4, 8]);
            let at = rng.below(n);
            let v = *rng.pick(&INTERESTING);
            let bytes = v.to_be_bytes();
            for k in 0..w.min(n - at) {
                b[at + k] = bytes[8 - w + k];
            }
        }
        3 if n > 0 => {
            let at = rng.below(n);
            let len = rng.below((n - at).min(64) + 1);
            b.drain(at..at + len);
        }
        4 => {
            let at = rng.below(n + 1);
            let len = rng.below(16) + 1;
            let ins: Vec<u8> = (0..len).map(|_| rng.next() as u8).collect();
            b.splice(at..at, ins);
        }
        5 if n > 0 => {
            // Duplicate a range (repeated sections, lines, messages).
            let at = rng.below(n);
            let len = rng.below((n - at).min(4096)) + 1;
            let chunk = b[at..at + len].to_vec();
            let to = rng.below(b.len() + 1);
            b.splice(to..to, chunk);
        }
        6 if n > 0 => {
            b.truncate(rng.below(n));
        }
        7 if !corpus.is_empty() => {
            // Splice a piece of another input.
            let other = rng.pick(corpus);
            if !other.is_empty() {
                let at = rng.below(other.len());
                let len = rng.below((other.len() - at).min(4096)) + 1;
                let to = rng.below(b.len() + 1);
                b.splice(to..to, other[at..at + len].iter().copied());
            }
        }
        8 if n > 1 => {
            // Copy a range over another place.
            let from = rng.below(n);
            let to = rng.below(n);
            let len = rng.below((n - from).min(n - to).min(64)) + 1;
            let chunk = b[from..from + len].to_vec();
            b[to..to + len].copy_from_slice(&chunk);
        }
        9 if n > 0 => {
            // Add or subtract a little from a byte (off-by-one lengths).
            let at = rng.below(n);
            let d = rng.below(33) as u8;
            b[at] = if rng.chance(2) {
                b[at].wrapping_add(d)
            } else {
                b[at].wrapping_sub(d)
            };
        }
        _ => {
            if n > 0 {
                let at = rng.below(n);
                b[at] = rng.next() as u8;
            }
        }
    }
}

/// One text-level mutation: numbers, strings, lines, keys, nesting.
pub fn mutate_text(rng: &mut Rng, t: &mut String, dictionary: &[String]) {
    let lines: Vec<&str> = t.lines().collect();
    match rng.below(9) {
        0 => {
            // Replace a number with an interesting one.
            let spans = number_spans(t);
            if !spans.is_empty() {
                let (a, z) = *rng.pick(&spans);
                let x: &str = NUMBERS[rng.below(NUMBERS.len())];
                t.replace_range(a..z, x);
            }
        }
        1 => {
            // Replace a quoted string's contents.
            if let Some(a) = nth_quote(t, rng)
                && let Some(len) = t[a + 1..].find('"')
            {
                let s = if rng.chance(40) {
                    "x".repeat(rng.below(5000))
                } else {
                    rng.pick(&STRINGS).to_string()
                };
                t.replace_range(a + 1..a + 1 + len, &s);
            }
        }
        2 if !lines.is_empty() => {
            // Duplicate a line (duplicate keys and tables).
            let k = rng.below(lines.len());
            let mut out: Vec<&str> = lines.clone();
            out.insert(rng.below(lines.len() + 1), lines[k]);
            *t = out.join("\n");
        }
        3 if !lines.is_empty() => {
            let k = rng.below(lines.len());
            let mut out = lines.clone();
            out.remove(k);
            *t = out.join("\n");
        }
        4 if lines.len() > 1 => {
            let (a, b) = (rng.below(lines.len()), rng.below(lines.len()));
            let mut out = lines.clone();
            out.swap(a, b);
            *t = out.join("\n");
        }
        5 if !dictionary.is_empty() => {
            // Insert a line seen in any seed (a key of another table).
            let mut out = lines.clone();
            let l = rng.pick(dictionary);
            out.insert(rng.below(lines.len() + 1), l);
            *t = out.join("\n");
        }
        6 => {
            // snake_case <-> kebab-case on one key.
            if let Some(k) = t.find('_') {
                t.replace_range(k..k + 1, "-");
            } else if let Some(k) = t.find('-') {
                t.replace_range(k..k + 1, "_");
            }
        }
        7 => {
            // Deep nesting: arrays and inline tables.
            let depth = if rng.chance(20) { rng.below(3000) } else { rng.below(40) } + 1;
            let v = if rng.chance(2) {
                format!("{}1{}", "[".repeat(depth), "]".repeat(depth))
            } else {
                format!("{}1{}", "{a=".repeat(depth), "}".repeat(depth))
            };
            let at = t.find('=').map(|k| k + 1).unwrap_or(t.len());
            let end = t[at..].find('\n').map(|e| at + e).unwrap_or(t.len());
            t.replace_range(at..end, &format!(" {v}"));
        }
        _ => {
            // Many copies of a line (counts: hazards, bindings, items).
            if !lines.is_empty() {
                let l = lines[rng.below(lines.len())];
                let copies = if rng.chance(50) { rng.below(2000) } else { rng.below(8) } + 1;
                let mut s = t.clone();
                for _ in 0..copies {
                    s.push('\n');
                    s.push_str(l);
                }
                *t = s;
            }
        }
    }
}

fn number_spans(t: &str) -> Vec<(usize, usize)> {
    let b = t.as_bytes();
    let mut spans = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(u8::is_ascii_digit)) {
            let a = i;
            i += 1;
            while i < b.len() && (b[i].is_ascii_digit() || matches!(b[i], b'.' | b'e' | b'E' | b'_' | b'+' | b'-')) {
                i += 1;
            }
            spans.push((a, i));
        } else {
            i += 1;
        }
    }
    spans
}

fn nth_quote(t: &str, rng: &mut Rng) -> Option<usize> {
    let qs: Vec<usize> = t.match_indices('"').map(|(k, _)| k).collect();
    if qs.is_empty() { None } else { Some(*rng.pick(&qs)) }
}

/// The lines of the seeds, for text mutations.
pub fn dictionary(seeds: &[Vec<u8>]) -> Vec<String> {
    let mut d: Vec<String> = seeds
        .iter()
        .filter_map(|s| std::str::from_utf8(s).ok())
        .flat_map(|s| s.lines().map(str::to_string))
        .filter(|l| !l.trim().is_empty())
        .collect();
    d.sort();
    d.dedup();
    d
}

/// What a campaign did.
#[derive(Debug, Clone, Default)]
pub struct Report {
    pub format: &'static str,
    pub inputs: u64,
    pub accepted: u64,
    pub panics: Vec<(u64, String)>,
    pub largest_alloc: usize,
    /// Wall-clock time of the slowest input (a shared machine's load adds
    /// to it) and CPU time of the slowest input (its own work).
    pub slowest: Duration,
    pub slowest_input: u64,
    pub slowest_cpu: Duration,
    pub slowest_cpu_input: u64,
    pub total: Duration,
    pub seed: u64,
}

/// CPU time of the calling thread.
pub fn thread_cpu() -> Duration {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: ts is a valid timespec to write to.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0;
    if ok {
        Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
    } else {
        Duration::ZERO
    }
}

impl Report {
    pub fn line(&self) -> String {
        self.line_at(self.total)
    }

    fn line_at(&self, total: Duration) -> String {
        format!(
            "fuzz {} (seed {}): {} inputs ({} accepted) in {:.1} s, {} panics, largest allocation {:.2} MiB, slowest input {:.3} s wall (#{}), {:.3} s CPU (#{}), process peak heap {:.1} MiB",
            self.format,
            self.seed,
            self.inputs,
            self.accepted,
            total.as_secs_f64(),
            self.panics.len(),
            self.largest_alloc as f64 / (1 << 20) as f64,
            self.slowest.as_secs_f64(),
            self.slowest_input,
            self.slowest_cpu.as_secs_f64(),
            self.slowest_cpu_input,
            peak_live() as f64 / (1 << 20) as f64,
        )
    }
}

/// Runs `n` inputs through `run` (which returns whether the parser accepted
/// the input): every fourth one generated by `generate`, the others mutated
/// from the corpus (the seeds and accepted inputs of at most
/// [`CORPUS_MAX_LEN`] bytes, at most 256 kept). `text` chooses text
/// mutations half the time. Inputs are cut to `max_len` bytes (the size limit
/// of the format's reader). The slowest input is saved as
/// `target/fuzz-failures/FORMAT-SEED-slowest-{wall,cpu}.bin`.
#[allow(clippy::too_many_arguments)]
pub fn campaign(
    format: &'static str,
    seed: u64,
    n: u64,
    seeds: Vec<Vec<u8>>,
    text: bool,
    max_len: usize,
    mut generate: impl FnMut(&mut Rng) -> Vec<u8>,
    mut run: impl FnMut(&[u8]) -> bool,
) -> Report {
    let dict = dictionary(&seeds);
    let mut corpus = seeds;
    let mut rng = Rng::new(seed);
    let mut report = Report {
        format,
        seed,
        ..Report::default()
    };
    let start = Instant::now();
    for i in 0..n {
        let mut input = if i % 4 == 0 || corpus.is_empty() {
            generate(&mut rng)
        } else {
            rng.pick(&corpus).clone()
        };
        let rounds = 1 + rng.below(4);
        for _ in 0..rounds {
            if text && rng.chance(2) {
                let mut s = String::from_utf8_lossy(&input).into_owned();
                mutate_text(&mut rng, &mut s, &dict);
                input = s.into_bytes();
            } else {
                mutate_bytes(&mut rng, &mut input, &corpus);
            }
        }
        // The format's reader refuses larger files.
        input.truncate(max_len);
        CURRENT.store(i as usize, Ordering::Relaxed);
        take_largest();
        let t0 = Instant::now();
        let c0 = thread_cpu();
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(&input)));
        let dt = t0.elapsed();
        let dc = thread_cpu().saturating_sub(c0);
        if dc > report.slowest_cpu {
            report.slowest_cpu = dc;
            report.slowest_cpu_input = i;
            if dc.as_millis() > 100 {
                save_failure(format, seed, u64::MAX - 1, &input);
            }
        }
        report.largest_alloc = report.largest_alloc.max(take_largest());
        if dt > report.slowest {
            report.slowest = dt;
            report.slowest_input = i;
            if dt.as_millis() > 100 {
                save_failure(format, seed, u64::MAX, &input);
            }
        }
        match outcome {
            Ok(true) => {
                report.accepted += 1;
                if input.len() > CORPUS_MAX_LEN {
                    // Kept out of the corpus: mutations of it would be slow.
                } else if corpus.len() < 256 {
                    corpus.push(input);
                } else {
                    let k = rng.below(corpus.len());
                    corpus[k] = input;
                }
            }
            Ok(false) => {}
            Err(p) => {
                let msg = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                save_failure(format, seed, i, &input);
                report.panics.push((i, msg));
            }
        }
        report.inputs += 1;
        if n >= 100_000 && (i + 1) % 50_000 == 0 {
            eprintln!("{} (so far)", report.line_at(start.elapsed()));
        }
    }
    report.total = start.elapsed();
    report
}

/// Saves a failing input under `target/fuzz-failures/`.
fn save_failure(format: &str, seed: u64, i: u64, input: &[u8]) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz-failures");
    let _ = std::fs::create_dir_all(&dir);
    let name = match i {
        u64::MAX => format!("{format}-{seed}-slowest-wall.bin"),
        n if n == u64::MAX - 1 => format!("{format}-{seed}-slowest-cpu.bin"),
        _ => format!("{format}-{seed}-{i}.bin"),
    };
    let _ = std::fs::write(dir.join(name), input);
}
