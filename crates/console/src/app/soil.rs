//! A per-cell summary of IIWD's soil for the map's soil layer.

/// How much soil drops have carried off around each cell, 0 (untouched) to 1
/// (the most eroded cell of the grid).
///
/// `soil` is indexed `cell * n_moves + move` as in [`wxplan_core::planner::Progress`].
/// A cell's erosion is `soil_init - min(soil of its outgoing edges)`, floored
/// at 0, over the grid's largest. Soil that rose above its initial value (the
/// `shah2009` update can raise it) counts as untouched. Returns `None` when the
/// table does not match the grid.
pub fn erosion(soil: &[f64], n_cells: usize, n_moves: usize, soil_init: f64) -> Option<Vec<f32>> {
    if n_moves == 0 || soil.len() != n_cells * n_moves {
        return None;
    }
    let mut out: Vec<f64> = soil
        .chunks_exact(n_moves)
        .map(|edges| {
            let min = edges
                .iter()
                .copied()
                .filter(|s| s.is_finite())
                .fold(f64::INFINITY, f64::min);
            if min.is_finite() {
                (soil_init - min).max(0.0)
            } else {
                0.0
            }
        })
        .collect();
    let max = out.iter().copied().fold(0.0, f64::max);
    if max > 0.0 {
        for e in &mut out {
            *e /= max;
        }
    }
    Some(out.into_iter().map(|e| e as f32).collect())
}

/// The soil layer of one snapshot: each cell's erosion (0..1 of the most
/// eroded, see [`erosion`]), its outgoing soil (the least soil on an edge
/// leaving it, as the planner holds it) and the cuts that grade erosion
/// into the layer's three shades by quantiles of this run's eroded cells.
#[derive(Debug, Clone, PartialEq)]
pub struct Soil {
    pub erosion: Vec<f32>,
    pub outgoing: Vec<f32>,
    pub cuts: [f32; 3],
}

impl Soil {
    /// From the planner's soil table (see [`erosion`]).
    pub fn new(soil: &[f64], n_cells: usize, n_moves: usize, soil_init: f64) -> Option<Soil> {
        let erosion = erosion(soil, n_cells, n_moves, soil_init)?;
        let outgoing = soil
            .chunks_exact(n_moves)
            .map(|edges| {
                edges
                    .iter()
                    .copied()
                    .filter(|s| s.is_finite())
                    .fold(f64::INFINITY, f64::min) as f32
            })
            .collect();
        let cuts = quantile_cuts(&erosion);
        Some(Soil {
            erosion,
            outgoing,
            cuts,
        })
    }

    /// The shade class of an erosion value: 0 untouched, 1..3 by the
    /// run's quartiles, 4 the most eroded cell(s).
    pub fn class(&self, e: f32) -> usize {
        if e <= 0.0 {
            0
        } else if e >= 1.0 {
            4
        } else if e <= self.cuts[0] {
            1
        } else if e <= self.cuts[1] {
            2
        } else {
            3
        }
    }
}

/// The drops layer of one snapshot: how many of the current iteration's
/// drops passed each cell, graded like the soil (0 none, 1..3 by the
/// quartiles of the cells passed, 4 the most passed).
#[derive(Debug, Clone, PartialEq)]
pub struct Drops {
    pub counts: Vec<u32>,
    /// Each count over the largest, 0..1.
    pub share: Vec<f32>,
    pub cuts: [f32; 3],
}

impl Drops {
    /// From the planner's visit counts (see [`wxplan_core::planner::Progress`]).
    pub fn new(counts: &[u32]) -> Drops {
        let max = counts.iter().copied().max().unwrap_or(0).max(1) as f32;
        let share: Vec<f32> = counts.iter().map(|&c| c as f32 / max).collect();
        let cuts = quantile_cuts(&share);
        Drops {
            counts: counts.to_vec(),
            share,
            cuts,
        }
    }

    /// The shade class of a cell: 0 no drop passed, 1..3 by the
    /// iteration's quartiles, 4 the most passed cell(s).
    pub fn class(&self, cell: usize) -> usize {
        match self.share.get(cell).copied() {
            None => 0,
            Some(e) if e <= 0.0 => 0,
            Some(e) if e >= 1.0 => 4,
            Some(e) if e <= self.cuts[0] => 1,
            Some(e) if e <= self.cuts[1] => 2,
            Some(_) => 3,
        }
    }
}

/// The quartiles (25, 50, 75 %) of the eroded cells' values (zeros left
/// out), so every shade is used however unevenly the drops spread.
pub fn quantile_cuts(erosion: &[f32]) -> [f32; 3] {
    let mut v: Vec<f32> = erosion.iter().copied().filter(|e| *e > 0.0 && *e < 1.0).collect();
    if v.is_empty() {
        return [0.25, 0.5, 0.75];
    }
    let mut at = |q: f64| {
        let k = ((v.len() - 1) as f64 * q).round() as usize;
        *v.select_nth_unstable_by(k, f32::total_cmp).1
    };
    [at(0.25), at(0.5), at(0.75)]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shades_follow_the_runs_quantiles() {
        // Most cells barely eroded, one path cell heavily: a fixed 0.25
        // step would paint them all the first shade.
        let mut soil = vec![1000.0; 10 * 2];
        for (i, d) in [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 400.0].iter().enumerate() {
            soil[2 * (i + 1)] = 1000.0 - d;
        }
        let s = Soil::new(&soil, 10, 2, 1000.0).expect("matches");
        let classes: Vec<usize> = s.erosion.iter().map(|&e| s.class(e)).collect();
        for k in 0..=4 {
            assert!(classes.contains(&k), "shade {k} unused: {classes:?}");
        }
        assert_eq!(classes[0], 0);
        assert_eq!(classes[9], 4);
        assert_eq!(s.outgoing[9], 600.0);
        assert_eq!(s.outgoing[0], 1000.0);
    }

    #[test]
    fn drops_grade_by_the_iterations_quartiles() {
        let counts = [0, 1, 2, 3, 4, 5, 6, 7, 8, 40];
        let d = Drops::new(&counts);
        let classes: Vec<usize> = (0..counts.len()).map(|c| d.class(c)).collect();
        for k in 0..=4 {
            assert!(classes.contains(&k), "shade {k} unused: {classes:?}");
        }
        assert_eq!((classes[0], classes[9]), (0, 4));
        assert!(classes.windows(2).all(|w| w[0] <= w[1]), "{classes:?}");
        assert_eq!(d.class(99), 0);
        assert_eq!(Drops::new(&[0, 0]).class(1), 0);
    }

    #[test]
    fn erosion_is_relative_to_the_most_eroded_cell() {
        // 3 cells x 2 moves.
        let soil = [1000.0, 1000.0, 600.0, 900.0, 1200.0, -200.0];
        let e = erosion(&soil, 3, 2, 1000.0).expect("matches");
        assert_eq!(e, vec![0.0, 400.0 / 1200.0, 1.0]);
        assert_eq!(erosion(&soil, 2, 2, 1000.0), None);
        assert_eq!(erosion(&[1000.0; 4], 2, 2, 1000.0), Some(vec![0.0, 0.0]));
    }
}
