//! The constrained least squares of the learner (`phase_space::fit::qp`, the paper's `lsqlin` on
//! Clarabel) against closed forms on problems small enough to solve by hand: a projection onto a
//! line, an active inequality, and the diagnosis of an infeasible problem (which families are to
//! blame, read from Clarabel's certificate of infeasibility and checked by removal), and the
//! lazy inequalities against every row at once.
use psm::phase_space::fit::qp::{Family, Lsq, Row};

fn row(entries: &[(usize, f64)]) -> Row {
    entries.to_vec()
}

/// min |x - (3, 1)|^2 s.t. x0 + x1 = 2: the projection of (3, 1) onto the line, (2, 0).
#[test]
fn equality_constrained_least_squares_is_the_projection() {
    let mut lsq = Lsq::new(2);
    lsq.add_square(&row(&[(0, 1.0)]), 3.0, 1.0);
    lsq.add_square(&row(&[(1, 1.0)]), 1.0, 1.0);
    lsq.add_eq(row(&[(0, 1.0), (1, 1.0)]), 2.0, Family::Boundary);
    let out = lsq.solve(0.0);
    assert!(out.ok, "{:?}", out.status);
    assert!((out.x[0] - 2.0).abs() < 1e-7 && out.x[1].abs() < 1e-7, "{:?}", out.x);
    // The objective at (2, 0): 1 + 1.
    assert!((out.objective - 2.0).abs() < 1e-6, "{}", out.objective);
    assert!(out.certificate.is_empty());
}

/// min (x - 3)^2 s.t. x <= 1: the bound is active, x = 1, objective 4.
#[test]
fn an_active_inequality_holds_at_its_bound() {
    let mut lsq = Lsq::new(1);
    lsq.add_square(&row(&[(0, 1.0)]), 3.0, 1.0);
    lsq.add_le(row(&[(0, 1.0)]), 1.0, Family::TorqueLimits);
    let out = lsq.solve(0.0);
    assert!(out.ok, "{:?}", out.status);
    assert!((out.x[0] - 1.0).abs() < 1e-6, "{:?}", out.x);
    assert!((out.objective - 4.0).abs() < 1e-5, "{}", out.objective);
}

/// x0 = 1 (boundary) against x0 <= 0 (torque limit) contradict each other; x1 = x2 (continuity)
/// and x2 <= 5 (joint limit) are beside the point. Removing either of the first two alone makes
/// the problem feasible: those two families, and no other, are named. A certificate of
/// infeasibility z (A^T z = 0, b^T z < 0) may weigh rows beside the point where they balance each
/// other (an interior-point certificate is not the sparsest); here they cannot, and carry none.
#[test]
fn diagnosis_names_the_families_that_contradict_each_other() {
    let mut lsq = Lsq::new(3);
    for i in 0..3 {
        lsq.add_square(&row(&[(i, 1.0)]), 0.5, 1.0);
    }
    lsq.add_eq(row(&[(0, 1.0)]), 1.0, Family::Boundary);
    lsq.add_eq(row(&[(1, 1.0), (2, -1.0)]), 0.0, Family::Continuity);
    lsq.add_le(row(&[(0, 1.0)]), 0.0, Family::TorqueLimits);
    lsq.add_le(row(&[(2, 1.0)]), 5.0, Family::JointLimits);
    let out = lsq.solve(1e-9);
    assert!(out.status.is_infeasible(), "{:?}", out.status);
    // Rows in order: Boundary, Continuity (equalities), TorqueLimits, JointLimits.
    let z = &out.certificate;
    assert_eq!(z.len(), 4);
    let top = z.iter().copied().fold(0.0, f64::max);
    assert!(top > 0.0 && (z[0] - top).abs() < 1e-6 * top && (z[2] - top).abs() < 1e-6 * top, "{z:?}");
    // x1 appears in the continuity row alone, so A^T z = 0 leaves it no weight, nor the joint
    // limit on x2 that it alone balances: those families are not tried by removal.
    assert!(z[1] < 1e-6 * top && z[3] < 1e-6 * top, "{z:?}");
    assert_eq!(lsq.diagnose(1e-9, &out, &|| false), vec![Family::TorqueLimits, Family::Boundary]);
    // Given up (the caller's error will not be reported, `stop`): no solve, nothing named.
    assert!(lsq.diagnose(1e-9, &out, &|| true).is_empty());
}

/// Two contradictions at once (x0 = 1 against x0 <= 0, x1 = 1 against x1 <= 0): no single family's
/// removal makes the problem feasible, so the diagnosis names the families of the certificate.
#[test]
fn diagnosis_without_a_single_culprit_names_the_certificates_families() {
    let mut lsq = Lsq::new(2);
    lsq.add_square(&row(&[(0, 1.0)]), 0.0, 1.0);
    lsq.add_square(&row(&[(1, 1.0)]), 0.0, 1.0);
    lsq.add_eq(row(&[(0, 1.0)]), 1.0, Family::Boundary);
    lsq.add_le(row(&[(0, 1.0)]), 0.0, Family::TorqueLimits);
    lsq.add_eq(row(&[(1, 1.0)]), 1.0, Family::Continuity);
    lsq.add_le(row(&[(1, 1.0)]), 0.0, Family::JointLimits);
    let out = lsq.solve(1e-9);
    assert!(out.status.is_infeasible(), "{:?}", out.status);
    let named = lsq.diagnose(1e-9, &out, &|| false);
    for f in &named {
        assert!(lsq.solve_without(1e-9, &[*f]).status.is_infeasible(), "{f:?} alone would not be named");
    }
    assert!(!named.is_empty() && named.len() <= 4, "{named:?}");
}

/// A random least-squares problem with equalities and inequalities in `n` variables, its values
/// drawn from `seed` (the same pattern for every seed).
fn random_problem(n: usize, seed: u64) -> Lsq {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut lsq = Lsq::new(n);
    for k in 0..3 * n {
        let r: Row = (0..4).map(|d| ((k + 3 * d) % n, rng.gen_range(-1.0..1.0))).collect();
        lsq.add_square(&r, rng.gen_range(-1.0..1.0), rng.gen_range(0.5..2.0));
    }
    lsq.add_eq((0..n).map(|i| (i, 1.0 + rng.gen_range(0.0..0.1))).collect(), 1.0, Family::Boundary);
    for i in 0..n / 2 {
        lsq.add_le(vec![(i, 1.0)], 0.05 + rng.gen_range(0.0..0.01), Family::JointLimits);
    }
    lsq
}

/// A solver kept for the next problem of the same pattern (Algorithm 2's alternations) gives
/// the solution a new solver gives, to the bit; a changed pattern gets a new solver.
#[test]
fn a_kept_solver_solves_as_a_new_one() {
    use psm::phase_space::fit::qp::{SolverCache, DEFAULT_MAX_ITER};
    let mut cache = SolverCache::default();
    for seed in 0..4 {
        let lsq = random_problem(12, seed);
        let (kept, fresh) = (lsq.solve_cached(0.0, DEFAULT_MAX_ITER, &mut cache), lsq.solve(0.0));
        assert!(fresh.ok && kept.ok, "{:?} {:?}", fresh.status, kept.status);
        assert_eq!(kept.x, fresh.x, "seed {seed}");
        assert_eq!(kept.iterations, fresh.iterations);
    }
    let other = random_problem(9, 0);
    assert_eq!(other.solve_cached(0.0, DEFAULT_MAX_ITER, &mut cache).x, other.solve(0.0).x);
}

/// Many squares summed block by block (`Lsq::squares`) give the problem row by row
/// (`Lsq::add_square`) gives: the same normal equations to rounding.
#[test]
fn squares_in_blocks_sum_as_row_by_row() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let n = 30;
    let rows: Vec<(Row, f64, f64)> = (0..200)
        .map(|k| {
            // Runs of rows on the same 8 variables, as a spline segment's, sometimes spanning two.
            let start = (k / 25) * 3;
            let len = if k % 7 == 0 { 11 } else { 8 };
            (
                (start..start + len).map(|i| (i % n, rng.gen_range(-1.0..1.0))).collect(),
                rng.gen_range(-1.0..1.0),
                rng.gen_range(0.0..2.0),
            )
        })
        .collect();
    let (mut by_row, mut by_block) = (Lsq::new(n), Lsq::new(n));
    for (r, t, w) in &rows {
        by_row.add_square(r, *t, *w);
    }
    {
        let mut sq = by_block.squares();
        for (k, (r, t, w)) in rows.iter().enumerate() {
            if k % 5 == 0 {
                // As a combination: r = 2 r - r.
                sq.add_combination(&[(2.0, r), (-1.0, r)], *t, *w);
            } else {
                sq.add(r, *t, *w);
            }
        }
    }
    let ((ha, ga), (hb, gb)) = (by_row.normal_equations(0.0), by_block.normal_equations(0.0));
    assert!(
        (&ha - &hb).amax() < 1e-12 * ha.amax() && (&ga - &gb).amax() < 1e-12 * ga.amax(),
        "{} {}",
        (&ha - &hb).amax(),
        (&ga - &gb).amax()
    );
    assert!(
        (by_row.objective(&[0.1; 30]) - by_block.objective(&[0.1; 30])).abs() < 1e-12 * by_row.objective(&[0.1; 30])
    );
    assert!((by_row.scale() - by_block.scale()).abs() < 1e-12 * by_row.scale());
}

/// The inequalities imposed lazily (`Lsq::solve_lazily`: from a few rows, then those the last
/// solution violates) give the solution with every row at once, on problems where a few of many
/// rows bind; an infeasible problem is found infeasible, whichever rows it starts from.
#[test]
fn lazy_rows_solve_as_every_row_at_once() {
    use rand::{Rng, SeedableRng};
    for seed in 0..4 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(10 + seed);
        let n = 20;
        let mut lsq = Lsq::new(n);
        for i in 0..n {
            lsq.add_square(&row(&[(i, 1.0)]), rng.gen_range(-1.0..1.0), 1.0);
        }
        // 300 random half-spaces a . x <= b, b drawn so that some cut the unconstrained optimum.
        for _ in 0..300 {
            let a: Row = (0..4).map(|_| (rng.gen_range(0..n), rng.gen_range(-1.0..1.0))).collect();
            lsq.add_le(a, rng.gen_range(0.0..1.0), Family::TorqueLimits);
        }
        let every = lsq.solve(0.0);
        let lazy = lsq.solve_lazily(0.0, &[], &[]);
        assert!(every.ok && lazy.ok, "seed {seed}: {:?} {:?}", every.status, lazy.status);
        let binding =
            lsq.le.iter().filter(|(a, b, _)| a.iter().map(|&(j, v)| v * every.x[j]).sum::<f64>() > b - 1e-6).count();
        assert!(binding > 0 && binding < 30, "seed {seed}: {binding} binding rows (the test wants a few)");
        let diff = every.x.iter().zip(&lazy.x).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(diff < 1e-6, "seed {seed}: lazy and every-row solutions differ by {diff}");
        // x0 = 2 (boundary) against x0 <= 0.5 (a joint limit).
        let mut infeasible = lsq.clone();
        infeasible.add_le(row(&[(0, 1.0)]), 0.5, Family::JointLimits);
        infeasible.add_eq(row(&[(0, 1.0)]), 2.0, Family::Boundary);
        let k = infeasible.le.len() - 1;
        for start in [vec![], vec![k]] {
            let out = infeasible.solve_lazily(0.0, &[], &start);
            assert!(out.status.is_infeasible(), "seed {seed}, start {start:?}: {:?}", out.status);
        }
        assert!(infeasible.solve_lazily(0.0, &[Family::JointLimits, Family::TorqueLimits], &[]).ok);
    }
}
