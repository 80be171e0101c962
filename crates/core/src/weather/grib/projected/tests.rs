use grib::def::grib2::template::{Template3_1, Template3_30, param_set};

use super::*;

fn earth(shape: u8, radius: u32) -> param_set::EarthShape {
    let sv = |v: u32| param_set::ScaledValue {
        scale_factor: 0,
        scaled_value: v,
    };
    param_set::EarthShape {
        shape,
        spherical_earth_radius: sv(radius),
        major_axis: sv(0),
        minor_axis: sv(0),
    }
}

/// The crate's own test grid (NDFD CONUS, 2.5 km), cut to 40 x 30 points.
fn lambert(scanning: u8, flags: u8) -> Template3_30 {
    Template3_30 {
        earth_shape: earth(1, 6_371_200),
        ni: 40,
        nj: 30,
        first_point_lat: 20_190_000,
        first_point_lon: 238_449_996,
        resolution_and_component_flags: param_set::ResolutionAndComponentFlags(flags),
        lad: 25_000_000,
        lov: 265_000_000,
        dx: 2_539_703,
        dy: 2_539_703,
        projection_centre: param_set::ProjectionCentreFlag(0),
        scanning_mode: param_set::ScanningMode(scanning),
        latin1: 25_000_000,
        latin2: 25_000_000,
        south_pole_lat: -90_000_000,
        south_pole_lon: 0,
    }
}

/// Every point's lat/lon agrees with the crate's, in the file's numbering.
fn same_points(tv: &Tv, g: &ProjGrid) {
    let ij = tv.ij().expect("ij");
    let pts = tv.latlons().expect("latlons");
    let mut n = 0;
    for ((i, j), (la, lo)) in ij.zip(pts) {
        let (pla, plo) = g.point(i, j).expect("point");
        assert!((pla - la).abs() < 1e-9, "lat at ({i}, {j}): {pla} vs {la}");
        let dlon = (plo - lo + 180.0).rem_euclid(360.0) - 180.0;
        assert!(dlon.abs() < 1e-9, "lon at ({i}, {j}): {plo} vs {lo}");
        // The point samples to itself.
        let w = g.weights(la, lo).expect("inside");
        let k = j * g.ni + i;
        let wk: f64 = w.iter().filter(|(x, _)| *x == k).map(|(_, wt)| wt).sum();
        assert!((wk - 1.0).abs() < 1e-6, "weight of ({i}, {j}) at itself: {wk}");
        n += 1;
    }
    assert_eq!(n, g.ni * g.nj);
}

#[test]
fn lambert_points_are_the_crates_in_every_scanning_mode() {
    for scanning in [0b0100_0000, 0b0000_0000, 0b1100_0000, 0b0101_0000] {
        let t = lambert(scanning, 0);
        let tv = Tv::Template30(t);
        let g = ProjGrid::read(&tv, 1200).expect("grid");
        same_points(&tv, &g);
    }
}

#[test]
fn lambert_wind_angle_is_the_cone_constant_times_the_longitude() {
    let tv = Tv::Template30(lambert(0b0100_0000, 0b0000_1000));
    let g = ProjGrid::read(&tv, 1200).expect("grid");
    assert!(g.grid_relative);
    // Tangent cone at 25N: n = sin 25.
    let n = 25f64.to_radians().sin();
    for k in [0, 17, 599, 1199] {
        let (la, lo) = g.point(k % 40, k / 40).expect("point");
        let want = n * ((lo - 265.0 + 180.0).rem_euclid(360.0) - 180.0).to_radians();
        let got = g.wind_angle(k).expect("angle");
        assert!((got - want).abs() < 1e-6, "at {la}, {lo}: {got} vs {want}");
    }
    let earth = ProjGrid::read(&Tv::Template30(lambert(0b0100_0000, 0)), 1200).expect("grid");
    assert_eq!(earth.wind_angle(5), None);
}

#[test]
fn rotated_points_are_the_crates() {
    // A COSMO-like grid: south pole at 40S 10E, 20 x 15 points of 0.5 deg.
    let t = Template3_1 {
        earth: earth(6, 0),
        lat_lon: param_set::LatLonGrid {
            grid: param_set::Grid {
                ni: 20,
                nj: 15,
                initial_production_domain_basic_angle: 0,
                basic_angle_subdivisions: u32::MAX,
                first_point_lat: -5_000_000,
                first_point_lon: 355_000_000,
                resolution_and_component_flags: param_set::ResolutionAndComponentFlags(0b0011_1000),
                last_point_lat: 2_000_000,
                last_point_lon: 4_500_000,
            },
            i_direction_inc: 500_000,
            j_direction_inc: 500_000,
            scanning_mode: param_set::ScanningMode(0b0100_0000),
        },
        rotation: param_set::Rotation {
            south_pole_lat: -40_000_000,
            south_pole_lon: 10_000_000,
            rot_angle: 0.0,
        },
    };
    let tv = Tv::Template1(t);
    let g = ProjGrid::read(&tv, 300).expect("grid");
    same_points(&tv, &g);
    assert!(g.grid_relative);
}

fn gaussian(nj: u32, first_lat: i32, last_lat: i32) -> Tv {
    use grib::def::grib2::template::Template3_40;
    Tv::Template40(Template3_40 {
        earth: earth(6, 0),
        gaussian: param_set::GaussianGrid {
            grid: param_set::Grid {
                ni: 8,
                nj,
                initial_production_domain_basic_angle: 0,
                basic_angle_subdivisions: u32::MAX,
                first_point_lat: first_lat,
                first_point_lon: 0,
                resolution_and_component_flags: param_set::ResolutionAndComponentFlags(0b0011_1000),
                last_point_lat: last_lat,
                last_point_lon: 315_000_000,
            },
            i_direction_inc: 45_000_000,
            n: 2,
            scanning_mode: param_set::ScanningMode(0),
        },
    })
}

#[test]
fn gaussian_rows_are_the_legendre_roots_whole_or_in_part() {
    // N = 2: latitudes asin of the roots of P4, +-0.8611363, +-0.3399810.
    let want = [0.861_136_311_594_052_6f64, 0.339_981_043_584_856_3].map(|x| x.asin().to_degrees());
    let g = ProjGrid::read(&gaussian(4, 59_444_000, -59_444_000), 32).expect("global");
    assert!(g.global);
    for (j, w) in [want[0], want[1], -want[1], -want[0]].into_iter().enumerate() {
        let (la, lo) = g.point(0, j).expect("point");
        assert!((la - w).abs() < 1e-9 && lo == 0.0, "row {j}: {la} vs {w}");
    }
    // Earth-relative whatever the flags say: the axes are east and north.
    assert!(!g.grid_relative);
    // The two middle rows alone.
    let g = ProjGrid::read(&gaussian(2, 19_875_000, -19_875_000), 16).expect("regional");
    assert!((g.point(0, 0).expect("p").0 - want[1]).abs() < 1e-9);
    assert!((g.point(0, 1).expect("p").0 + want[1]).abs() < 1e-9);
    // Across the last column and the first (315E .. 360E) a global grid
    // interpolates between them.
    let g = ProjGrid::read(&gaussian(4, 59_444_000, -59_444_000), 32).expect("global");
    let w = g.weights(0.0, 337.5).expect("inside");
    let cols: Vec<usize> = w.iter().map(|(k, _)| k % 8).collect();
    assert_eq!(cols, vec![7, 0, 7, 0]);
    assert!((w[0].1 + w[2].1 - 0.5).abs() < 1e-9);
}
