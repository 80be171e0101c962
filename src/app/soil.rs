//! A per-cell summary of IIWD's soil for the map's soil layer.

/// How much soil drops have carried off around each cell, 0 (untouched) to 1
/// (the most eroded cell of the grid).
///
/// `soil` is indexed `cell * n_moves + move` as in [`crate::planner::Progress`].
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

#[cfg(test)]
mod tests {
    use super::*;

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
