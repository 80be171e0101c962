use super::*;
use crate::meteo;

fn takeoff() -> DateTime<Utc> {
    crate::mission::default_takeoff()
}

/// The KMG-DLC planning domain (lat 22-42, lon 99.5-124.75) at `step` deg.
fn domain(step: f64) -> Vec<(f64, f64)> {
    let mut pts = Vec::new();
    let (nr, nc) = ((20.0 / step).round() as usize, (25.25 / step).round() as usize);
    for r in 0..=nr {
        for c in 0..=nc {
            pts.push((22.0 + r as f64 * step, 99.5 + c as f64 * step));
        }
    }
    pts
}

/// Fractions over the domain and products of cells with Ic > 50 and with
/// DoR >= 2 at altitude `z`.
fn fractions(src: &Synthetic, products: &[usize], z: f64, step: f64) -> (f64, f64) {
    let (mut ic, mut conv, mut n) = (0usize, 0usize, 0usize);
    for &p in products {
        for &(la, lo) in &domain(step) {
            let a = src
                .column(p, la, lo)
                .at_altitude(z)
                .expect("the levels bracket 2000-6000 m");
            if meteo::icing_index(a.t_c, a.rh_pct) > 50.0 {
                ic += 1;
            }
            if meteo::degree_of_richardson(a.ri) >= 2 {
                conv += 1;
            }
            n += 1;
        }
    }
    (ic as f64 / n as f64, conv as f64 / n as f64)
}

#[test]
fn products_every_three_hours_for_a_week() {
    let src = Synthetic::new(7, takeoff());
    let t = src.valid_times();
    assert_eq!(t.len(), 57);
    assert_eq!(t[0], takeoff());
    assert_eq!(t[56] - t[0], Duration::days(7));
    assert!(t.windows(2).all(|w| w[1] - w[0] == Duration::hours(3)));
    assert_eq!(src.info().reference_time, Some(takeoff()));
    assert_eq!(src.column(57, 30.0, 110.0), Column::default());
    let later = Synthetic::issued(7, takeoff(), takeoff() + Duration::hours(6));
    assert_eq!(later.valid_times(), t);
    assert_eq!(later.info().reference_time, Some(takeoff() + Duration::hours(6)));
}

#[test]
fn a_seed_is_one_atmosphere_in_time() {
    // Products starting 3 h later show the same weather at the same valid
    // time, as forecast at the same issue time.
    let t0 = takeoff() + Duration::days(2);
    let issue = t0 + Duration::hours(6);
    let a = Synthetic::issued(11, t0, issue);
    let b = Synthetic::issued(11, t0 + Duration::hours(3), issue);
    assert_eq!(a.valid_times()[5], b.valid_times()[4]);
    for &(la, lo) in domain(2.5).iter() {
        assert_eq!(a.column(5, la, lo), b.column(4, la, lo));
    }
    // And a week later it is other weather, not the same pattern again.
    let c = Synthetic::new(11, t0 + Duration::days(7));
    assert_ne!(Synthetic::new(11, t0).column(0, 30.0, 110.0), c.column(0, 30.0, 110.0));
}

#[test]
fn same_seed_same_columns_other_seed_other_columns() {
    let a = Synthetic::new(2020, takeoff());
    let b = Synthetic::new(2020, takeoff());
    let c = Synthetic::new(2021, takeoff());
    let mut differ = 0;
    for p in [0, 13, 56] {
        for &(la, lo) in domain(2.5).iter() {
            let (ca, cb, cc) = (a.column(p, la, lo), b.column(p, la, lo), c.column(p, la, lo));
            for (x, y) in ca.levels.iter().zip(&cb.levels) {
                for (u, v) in [(x.gh_m, y.gh_m), (x.t_k, y.t_k), (x.rh_pct, y.rh_pct), (x.u_ms, y.u_ms)] {
                    assert_eq!(u.to_bits(), v.to_bits());
                }
                assert_eq!(x.v_ms.to_bits(), y.v_ms.to_bits());
            }
            if ca != cc {
                differ += 1;
            }
        }
    }
    assert_eq!(
        differ,
        3 * domain(2.5).len(),
        "another seed must give other weather everywhere"
    );
}

#[test]
fn heights_are_hydrostatic_and_near_the_standard_atmosphere() {
    let src = Synthetic::new(2020, takeoff());
    let pts = domain(1.0);
    let mut mean = [0.0; N_LEVELS];
    let mut n = 0.0;
    for p in (0..57).step_by(4) {
        for &(la, lo) in &pts {
            let col = src.column(p, la, lo);
            assert_eq!(col.levels.len(), N_LEVELS);
            assert_eq!(col.surface_m, None);
            for (k, w) in col.levels.windows(2).enumerate() {
                assert!(w[1].gh_m > w[0].gh_m + 100.0, "heights must increase: {k} {w:?}");
                let dz = R_OVER_G * 0.5 * (w[0].t_k + w[1].t_k) * (w[0].p_hpa / w[1].p_hpa).ln();
                assert!((w[1].gh_m - w[0].gh_m - dz).abs() < 1e-6, "hypsometric equation");
            }
            for (m, l) in mean.iter_mut().zip(&col.levels) {
                *m += l.gh_m;
            }
            n += 1.0;
        }
    }
    // ISA heights of 850, 500 and 300 hPa.
    for (k, isa) in [(2, 1457.0), (5, 5574.0), (7, 9164.0)] {
        let z = mean[k] / n;
        println!("{} hPa: mean height {z:.0} m, ISA {isa} m", LEVELS_HPA[k]);
        assert!((z - isa).abs() < 0.08 * isa, "{} hPa at {z:.0} m", LEVELS_HPA[k]);
    }
}

#[test]
fn lapse_rate_and_westerlies_over_china() {
    let src = Synthetic::new(2020, takeoff());
    let pts = domain(1.0);
    let (mut lapse, mut u850, mut u500, mut n) = (0.0, 0.0, 0.0, 0.0);
    for p in (0..57).step_by(4) {
        for &(la, lo) in &pts {
            let col = src.column(p, la, lo);
            let (a, b) = (&col.levels[2], &col.levels[5]);
            lapse += (a.t_k - b.t_k) / (b.gh_m - a.gh_m) * 1000.0;
            u850 += a.u_ms;
            u500 += b.u_ms;
            n += 1.0;
        }
    }
    let (lapse, u850, u500) = (lapse / n, u850 / n, u500 / n);
    println!("lapse 850-500 hPa {lapse:.2} K/km, mean u 850 hPa {u850:.1} m/s, 500 hPa {u500:.1} m/s");
    assert!((5.0..8.0).contains(&lapse), "{lapse}");
    assert!(u500 > u850 + 3.0, "{u500} vs {u850}");
}

#[test]
fn temperature_falls_with_latitude() {
    let src = Synthetic::new(2020, takeoff());
    let mean_t = |lat: f64, z: f64| {
        let mut s = 0.0;
        for p in (0..57).step_by(4) {
            for c in 0..=20 {
                s += src
                    .column(p, lat, 100.0 + c as f64)
                    .at_altitude(z)
                    .expect("bracketed")
                    .t_c;
            }
        }
        s / (15.0 * 21.0)
    };
    let (s6, n6, s2, n2) = (
        mean_t(25.0, 6000.0),
        mean_t(40.0, 6000.0),
        mean_t(25.0, 2000.0),
        mean_t(40.0, 2000.0),
    );
    println!("T at 6000 m: 25N {s6:.1} C, 40N {n6:.1} C; at 2000 m: 25N {s2:.1} C, 40N {n2:.1} C");
    assert!(s6 > n6 + 5.0 && s2 > n2 + 5.0);
    // The -14..0 C layer contains 6000 m in the south, not in the north.
    assert!((-14.0..0.0).contains(&s6) && n6 < -14.0);
    assert!(s2 > 0.0 && n2 > 0.0);
}

#[test]
fn icing_at_6000_m_on_takeoff_day_and_hardly_any_at_2000_m() {
    let src = Synthetic::new(2020, takeoff());
    let day: Vec<usize> = (0..8).collect();
    let (ic6, _) = fractions(&src, &day, 6000.0, 0.25);
    let (ic2, _) = fractions(&src, &day, 2000.0, 0.25);
    println!(
        "take-off day, KMG-DLC domain: Ic > 50 at 6000 m {:.2} %, at 2000 m {:.3} %",
        100.0 * ic6,
        100.0 * ic2
    );
    assert!(ic6 > 0.005, "{ic6}");
    assert!(ic2 < 0.002, "{ic2}");
}

#[test]
fn convective_instability_is_common_low_and_rare_high() {
    let every_other: Vec<usize> = (0..57).step_by(2).collect();
    for seed in [2020, 1, 2] {
        let src = Synthetic::new(seed, takeoff());
        let mut conv = Vec::new();
        for z in [2000.0, 3000.0, 4000.0, 5000.0, 6000.0] {
            let (ic, c) = fractions(&src, &every_other, z, 0.5);
            println!(
                "seed {seed}, {z} m, 7 days: Ic > 50 {:.2} %, DoR >= 2 {:.2} %",
                100.0 * ic,
                100.0 * c
            );
            conv.push(c);
        }
        let (c2, c6) = (conv[0], conv[4]);
        assert!(c2 > 0.01, "seed {seed}: DoR >= 2 at 2000 m in {c2}");
        assert!(c2 > 5.0 * c6, "seed {seed}: {c2} at 2000 m vs {c6} at 6000 m");
    }
}

fn max_and_mean<F: Fn(&LevelValues, &LevelValues) -> f64>(pairs: &[(Column, Column)], f: F) -> (f64, f64) {
    let (mut max, mut sum, mut n) = (0.0f64, 0.0, 0.0);
    for (a, b) in pairs {
        for (x, y) in a.levels.iter().zip(&b.levels) {
            let d = f(x, y).abs();
            max = max.max(d);
            sum += d;
            n += 1.0;
        }
    }
    (max, sum / n)
}

type FieldDiff = fn(&LevelValues, &LevelValues) -> f64;

fn assert_smooth(what: &str, pairs: &[(Column, Column)], bounds: [(f64, f64); 5]) {
    let fields: [(&str, FieldDiff); 5] = [
        ("T", |x, y| x.t_k - y.t_k),
        ("RH", |x, y| x.rh_pct - y.rh_pct),
        ("u", |x, y| x.u_ms - y.u_ms),
        ("v", |x, y| x.v_ms - y.v_ms),
        ("gh", |x, y| x.gh_m - y.gh_m),
    ];
    for ((name, f), (max_bound, mean_bound)) in fields.into_iter().zip(bounds) {
        let (max, mean) = max_and_mean(pairs, f);
        println!("{what}: {name} differs by at most {max:.2}, on average {mean:.3}");
        assert!(max <= max_bound && mean <= mean_bound, "{what}: {name} {max} / {mean}");
    }
}

#[test]
fn fields_change_smoothly_between_products_and_cells() {
    let src = Synthetic::new(2020, takeoff());
    let pts = domain(0.5);
    let mut in_time = Vec::new();
    for p in (0..56).step_by(3) {
        for &(la, lo) in &pts {
            in_time.push((src.column(p, la, lo), src.column(p + 1, la, lo)));
        }
    }
    // In 3 h the morning growth of the mixed layer and convection starting
    // or a cell passing change T most (in the real atmosphere by up to
    // 10-15 K near the ground); on average fields change little.
    assert_smooth(
        "adjacent products",
        &in_time,
        [(15.0, 1.0), (60.0, 6.0), (10.0, 1.5), (10.0, 1.5), (120.0, 15.0)],
    );
    let mut in_space = Vec::new();
    for p in (0..57).step_by(8) {
        for &(la, lo) in &pts {
            in_space.push((src.column(p, la, lo), src.column(p, la, lo + 0.25)));
            in_space.push((src.column(p, la, lo), src.column(p, la + 0.25, lo)));
        }
    }
    assert_smooth(
        "adjacent 0.25 deg cells",
        &in_space,
        [(6.0, 0.3), (40.0, 3.0), (3.0, 0.5), (3.0, 0.5), (40.0, 5.0)],
    );
}

#[test]
fn fields_are_continuous_in_time_and_space() {
    // No jumps: a hundred times smaller a step gives (about) a hundred
    // times smaller a change; a jump would stay the same size.
    let src = Synthetic::new(2020, takeoff());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let diff = |a: &Column, b: &Column, out: &mut [f64; 5]| {
        for (x, y) in a.levels.iter().zip(&b.levels) {
            let d = [
                x.t_k - y.t_k,
                x.rh_pct - y.rh_pct,
                x.u_ms - y.u_ms,
                x.v_ms - y.v_ms,
                x.gh_m - y.gh_m,
            ];
            for (o, v) in out.iter_mut().zip(d) {
                *o = o.max(v.abs());
            }
        }
    };
    let hour = |t: f64| (t % 24.0 + 24.0) % 24.0;
    let mut worst = [[0.0f64; 5]; 4];
    for _ in 0..3000 {
        let t_h = rng.random_range(0.0..168.0);
        let (la, lo) = (rng.random_range(15.0..50.0), rng.random_range(90.0..130.0));
        let s0 = src.p.state(t_h, 0.0, hour(t_h));
        let c0 = src.column_at(&s0, la, lo);
        for (i, step) in [1e-2, 1e-4].into_iter().enumerate() {
            let s1 = src.p.state(t_h + step, 0.0, hour(t_h + step));
            diff(&c0, &src.column_at(&s1, la, lo), &mut worst[i]);
            diff(&c0, &src.column_at(&s0, la + step, lo + step), &mut worst[2 + i]);
        }
    }
    let names = ["T", "RH", "u", "v", "gh"];
    for (what, coarse, fine) in [("time (h)", worst[0], worst[1]), ("space (deg)", worst[2], worst[3])] {
        for k in 0..5 {
            println!(
                "{what}: largest {} change over 1e-2 {:.2e}, over 1e-4 {:.2e}",
                names[k], coarse[k], fine[k]
            );
            assert!(coarse[k] > 0.0 && fine[k] < 0.05 * coarse[k], "{what} {}", names[k]);
        }
    }
}

#[test]
fn plausible_and_finite_anywhere() {
    let src = Synthetic::new(99, takeoff());
    for p in [0, 30, 56] {
        for i in 0..=72 {
            let lat = -89.9 + 2.5 * i as f64;
            for j in 0..=72 {
                let lon = -180.0 + 7.5 * j as f64;
                let col = src.column(p, lat, lon);
                assert!(col.levels.windows(2).all(|w| w[1].gh_m > w[0].gh_m), "{lat} {lon}");
                for l in &col.levels {
                    assert!((180.0..335.0).contains(&l.t_k), "T {l:?} at {lat} {lon}");
                    assert!((0.0..=100.0).contains(&l.rh_pct), "RH {l:?} at {lat} {lon}");
                    assert!(
                        l.u_ms.abs() < 120.0 && l.v_ms.abs() < 120.0,
                        "wind {l:?} at {lat} {lon}"
                    );
                    assert!(l.gh_m > -500.0 && l.gh_m < 14_000.0, "gh {l:?} at {lat} {lon}");
                }
            }
        }
    }
    // Longitude is periodic.
    assert_eq!(
        src.column(5, 30.0, -60.0).levels[5].t_k,
        src.column(5, 30.0, 300.0).levels[5].t_k
    );
    let nan = src.column(0, f64::NAN, 110.0);
    assert!(nan.at_altitude(6000.0).is_err());
}

#[test]
fn wind_is_non_divergent() {
    // Divergence on the sphere by centred differences: (1/(a cos phi))
    // (du/dlambda + d(v cos phi)/dphi).
    let src = Synthetic::new(2020, takeoff());
    let h = 0.01f64;
    let (mut div, mut vort) = (0.0f64, 0.0f64);
    for &(la, lo) in domain(2.0).iter() {
        for k in [2, 5, 7] {
            let at = |dla: f64, dlo: f64| src.column(10, la + dla, lo + dlo).levels[k];
            let (e, w, n, s) = (at(0.0, h), at(0.0, -h), at(h, 0.0), at(-h, 0.0));
            let hr = h.to_radians();
            let cos = |d: f64| (la + d).to_radians().cos();
            let dudl = (e.u_ms - w.u_ms) / (2.0 * hr);
            let dvcos = (n.v_ms * cos(h) - s.v_ms * cos(-h)) / (2.0 * hr);
            let dvdl = (e.v_ms - w.v_ms) / (2.0 * hr);
            let ducos = (n.u_ms * cos(h) - s.u_ms * cos(-h)) / (2.0 * hr);
            let a = EARTH_RADIUS_M * cos(0.0);
            div = div.max(((dudl + dvcos) / a).abs());
            vort = vort.max(((dvdl - ducos) / a).abs());
        }
    }
    println!("max |divergence| {div:.2e} 1/s, max |vorticity| {vort:.2e} 1/s");
    assert!(vort > 1e-5, "the waves must turn the wind");
    assert!(div < 1e-3 * vort, "{div} vs {vort}");
}

/// Mean absolute differences of T and u at 850, 500 and 300 hPa over the
/// domain between two sources at one product.
fn disagreement(a: &Synthetic, b: &Synthetic, product: usize) -> (f64, f64) {
    let (mut dt, mut du, mut n) = (0.0, 0.0, 0.0);
    for &(la, lo) in domain(1.0).iter() {
        let (ca, cb) = (a.column(product, la, lo), b.column(product, la, lo));
        for k in [2, 5, 7] {
            dt += (ca.levels[k].t_k - cb.levels[k].t_k).abs();
            du += (ca.levels[k].u_ms - cb.levels[k].u_ms).abs();
            n += 1.0;
        }
    }
    (dt / n, du / n)
}

#[test]
fn forecast_error_grows_with_lead_time() {
    let t0 = takeoff();
    let forecast = Synthetic::new(2020, t0);
    // Issued after the last product: every product is the analysis.
    let truth = Synthetic::issued(2020, t0, t0 + Duration::days(8));
    assert_eq!(disagreement(&forecast, &truth, 0), (0.0, 0.0));
    let mut last = (0.0, 0.0);
    for (product, lead_h) in [(1, 3), (8, 24), (24, 72), (48, 144)] {
        let (dt, du) = disagreement(&forecast, &truth, product);
        println!("lead {lead_h:3} h: mean |dT| {dt:.2} K, mean |du| {du:.2} m/s");
        assert!(dt > last.0 && du > last.1, "lead {lead_h} h: {dt} {du} after {last:?}");
        last = (dt, du);
    }
    assert!(
        last.0 > 0.5 && last.1 > 1.0,
        "a 6-day forecast must be visibly wrong: {last:?}"
    );
    // The forecast issued 3 h later is a little different, less than
    // either is from the truth.
    let later = Synthetic::issued(2020, t0, t0 + Duration::hours(3));
    assert_eq!(disagreement(&later, &truth, 1), (0.0, 0.0));
    for product in [8, 24, 48] {
        let (dt, du) = disagreement(&forecast, &later, product);
        let (et, eu) = disagreement(&forecast, &truth, product);
        println!("product {product}: issued 3 h apart differ by {dt:.2} K, {du:.2} m/s; error {et:.2} K, {eu:.2} m/s");
        assert!(dt > 0.0 && du > 0.0);
        assert!(dt < 0.5 * et && du < 0.5 * eu);
    }
}
