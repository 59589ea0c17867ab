//! Stacking refinement: a discrete local search over the ply angles of a laminate, scored by
//! a caller's function (in flexaero, the aeroelastic model itself).
//!
//! The stacking closest to the continuous optimum in lamination-parameter space is not the
//! best realisable laminate in performance (CDi depends on V very unevenly), so after the
//! closest stackings have been re-analysed, the best of them is improved by steepest descent
//! on the angle grid: each step analyses every neighbour (one ply moved to the next allowed
//! angle either way, fibre directions taken modulo 180°) and moves to the best one if it is
//! better, until no neighbour improves or the evaluation budget is spent. Stackings are
//! compared by (constraint violation, CDi) lexicographically, so a feasible laminate always
//! beats an infeasible one. The in-plane lamination parameters do not depend on the ply order,
//! so stackings are identified by their sorted angles and none is analysed twice.

use std::collections::HashSet;

use rayon::prelude::*;

/// The score of one analysed laminate: lower is better, violation first.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaminateScore {
    /// Summed constraint violation (0: every requirement met).
    pub violation: f64,
    /// CDi at the design speed.
    pub cdi: f64,
}

impl LaminateScore {
    /// The ranking of two laminates: by violation, then by CDi (`Less`: `self` is better).
    pub fn order(&self, other: &LaminateScore) -> std::cmp::Ordering {
        self.violation
            .total_cmp(&other.violation)
            .then(self.cdi.total_cmp(&other.cdi))
    }
}

/// The result of [`refine_stacking`].
#[derive(Debug, Clone, PartialEq)]
pub struct Refinement {
    /// The best stacking found [deg] (sorted ascending).
    pub angles_deg: Vec<f64>,
    /// Its score.
    pub score: LaminateScore,
    /// Laminates analysed by the search (each one score evaluation).
    pub evaluations: usize,
    /// Accepted moves.
    pub steps: usize,
}

/// The identity of a stacking for the in-plane parameters: its angles modulo 180° in
/// (−90, 90], sorted, in micro-degrees.
pub fn stacking_key(angles_deg: &[f64]) -> Vec<i64> {
    let mut key: Vec<i64> = angles_deg
        .iter()
        .map(|&a| {
            let mut w = a.rem_euclid(180.0);
            if w > 90.0 {
                w -= 180.0;
            }
            (w * 1e6).round() as i64
        })
        .collect();
    key.sort_unstable();
    key
}

/// The allowed angles next to `angle` on either side, fibre directions modulo 180°: the
/// smallest positive and the smallest negative difference (none when `allowed` holds no
/// other direction).
fn adjacent(angle: f64, allowed_deg: &[f64]) -> Vec<f64> {
    let offset = |b: f64| (b - angle).rem_euclid(180.0);
    let others = allowed_deg
        .iter()
        .copied()
        .filter(|&b| offset(b) > 1e-9 && offset(b) < 180.0 - 1e-9);
    let up = others
        .clone()
        .min_by(|a, b| offset(*a).total_cmp(&offset(*b)));
    let down = others.max_by(|a, b| offset(*a).total_cmp(&offset(*b)));
    let mut out: Vec<f64> = up.into_iter().chain(down).collect();
    out.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    out
}

/// Every stacking one move from `angles_deg`: one ply to an adjacent allowed angle
/// ([`adjacent`]), sorted, distinct.
pub fn neighbours(angles_deg: &[f64], allowed_deg: &[f64]) -> Vec<Vec<f64>> {
    let mut seen = HashSet::new();
    let mut out = Vec::new();
    for k in 0..angles_deg.len() {
        for a in adjacent(angles_deg[k], allowed_deg) {
            let mut next = angles_deg.to_vec();
            next[k] = a;
            next.sort_by(f64::total_cmp);
            if seen.insert(stacking_key(&next)) {
                out.push(next);
            }
        }
    }
    out
}

/// Steepest descent from `start` (already scored `start_score`) over the angle grid
/// `allowed_deg`, analysing at most `budget` laminates with `score` (in parallel within a
/// step); `analysed` holds the keys ([`stacking_key`]) of laminates already analysed, which
/// are not analysed again. The first error of `score` stops the search and is returned.
pub fn refine_stacking<E: Send>(
    start: &[f64],
    start_score: LaminateScore,
    allowed_deg: &[f64],
    budget: usize,
    analysed: &mut HashSet<Vec<i64>>,
    score: impl Fn(&[f64]) -> Result<LaminateScore, E> + Sync,
) -> Result<Refinement, E> {
    let mut best = start.to_vec();
    best.sort_by(f64::total_cmp);
    let mut best_score = start_score;
    analysed.insert(stacking_key(&best));
    let (mut evaluations, mut steps) = (0, 0);
    while evaluations < budget {
        let fresh: Vec<Vec<f64>> = neighbours(&best, allowed_deg)
            .into_iter()
            .filter(|n| !analysed.contains(&stacking_key(n)))
            .take(budget - evaluations)
            .collect();
        if fresh.is_empty() {
            break;
        }
        let scores = fresh
            .par_iter()
            .map(|n| score(n))
            .collect::<Result<Vec<_>, _>>()?;
        evaluations += fresh.len();
        for n in &fresh {
            analysed.insert(stacking_key(n));
        }
        let step = scores
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.order(b.1))
            .filter(|(_, s)| s.order(&best_score).is_lt());
        match step {
            Some((i, s)) => {
                best = fresh[i].clone();
                best_score = *s;
                steps += 1;
            }
            None => break,
        }
    }
    Ok(Refinement {
        angles_deg: best,
        score: best_score,
        evaluations,
        steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GRID: [f64; 12] = [
        -75.0, -60.0, -45.0, -30.0, -15.0, 0.0, 15.0, 30.0, 45.0, 60.0, 75.0, 90.0,
    ];

    #[test]
    fn adjacent_angles_wrap_around_the_fibre_direction() {
        assert_eq!(adjacent(0.0, &GRID), vec![15.0, -15.0]);
        // 90° and −90° are one direction: its neighbours are −75° and 75°.
        assert_eq!(adjacent(90.0, &GRID), vec![-75.0, 75.0]);
        assert_eq!(adjacent(-75.0, &GRID), vec![-60.0, 90.0]);
        assert!(adjacent(0.0, &[0.0]).is_empty());
        assert_eq!(adjacent(0.0, &[0.0, 90.0]), vec![90.0]);
    }

    #[test]
    fn neighbours_move_one_ply_and_are_distinct_multisets() {
        // [0/0]: moving either ply gives the same two multisets.
        let n = neighbours(&[0.0, 0.0], &GRID);
        assert_eq!(n, vec![vec![0.0, 15.0], vec![-15.0, 0.0]]);
        // [0/45/90]: 3 plies × 2 moves, all distinct.
        let n = neighbours(&[0.0, 45.0, 90.0], &GRID);
        assert_eq!(n.len(), 6);
        let keys: HashSet<_> = n.iter().map(|s| stacking_key(s)).collect();
        assert_eq!(keys.len(), 6);
        assert_eq!(stacking_key(&[90.0, 0.0]), stacking_key(&[0.0, -90.0]));
    }

    #[test]
    fn descent_reaches_the_grid_minimum_of_a_separable_score_and_never_repeats_a_laminate() {
        // Score Σ (θ − 30)² (in 15° units, θ as written in (−90, 90]), minimum [30/30/30] on
        // the grid. From [−75/0/90]: −75 → 90 (the same neighbourhood modulo 180°, and the
        // best move) → 75 → … → 30 is 5 steps, 0 → 15 → 30 is 2, 90 → … → 30 is 4.
        let count = std::sync::atomic::AtomicUsize::new(0);
        let score = |a: &[f64]| {
            count.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            Ok::<_, std::convert::Infallible>(LaminateScore {
                violation: 0.0,
                cdi: a.iter().map(|x| ((x - 30.0) / 15.0).powi(2)).sum(),
            })
        };
        let start = [-75.0, 0.0, 90.0];
        let start_score = score(&start).unwrap();
        let mut analysed = HashSet::new();
        let r = refine_stacking(&start, start_score, &GRID, 1000, &mut analysed, score).unwrap();
        assert_eq!(r.angles_deg, vec![30.0, 30.0, 30.0]);
        assert_eq!(r.score.cdi, 0.0);
        assert_eq!(r.steps, 5 + 2 + 4);
        // Every analysed laminate is distinct (the start was scored outside the search).
        assert_eq!(
            count.load(std::sync::atomic::Ordering::Relaxed),
            r.evaluations + 1
        );
        assert_eq!(analysed.len(), r.evaluations + 1);
    }

    #[test]
    fn descent_prefers_feasible_laminates_and_respects_the_budget() {
        // Infeasible (violation 1) below 0°, CDi falling toward −90°: the search stays at the
        // feasible boundary.
        let score = |a: &[f64]| {
            Ok::<_, std::convert::Infallible>(LaminateScore {
                violation: if a.iter().any(|&x| x < 0.0) { 1.0 } else { 0.0 },
                cdi: a.iter().sum(),
            })
        };
        let mut analysed = HashSet::new();
        let r = refine_stacking(
            &[45.0],
            score(&[45.0]).unwrap(),
            &GRID,
            1000,
            &mut analysed,
            score,
        )
        .unwrap();
        assert_eq!(r.angles_deg, vec![0.0]);
        let mut analysed = HashSet::new();
        let r = refine_stacking(
            &[45.0],
            score(&[45.0]).unwrap(),
            &GRID,
            3,
            &mut analysed,
            score,
        )
        .unwrap();
        assert_eq!(r.evaluations, 3);
        assert_eq!(r.angles_deg, vec![15.0]);
    }
}
