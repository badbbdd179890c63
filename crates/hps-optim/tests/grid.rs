//! The 1-D grid search against hand-computed grids.

use hps_optim::grid_search;

/// (x − 0.3)² on 11 points of [0, 1]: grid 0, 0.1, …, 1 (spacing 0.1); the
/// best point is x = 0.3 (exact minimiser on the grid), f = 0 up to
/// round-off of 0.1·3.
#[test]
fn grid_finds_the_minimiser_on_the_grid() {
    let g = grid_search(|x| (x - 0.3).powi(2), 0.0, 1.0, 11).unwrap();
    assert_eq!(g.x.len(), 11);
    assert_eq!(g.x[10], 1.0);
    assert!((g.spacing() - 0.1).abs() < 1e-15);
    assert_eq!(g.best, Some(3));
    assert!(g.f_min().unwrap() < 1e-30);
}

/// NaN and infinite values are skipped; all non-finite gives no best point.
#[test]
fn non_finite_values_are_skipped() {
    let g = grid_search(|x| if x < 0.5 { f64::NAN } else { x }, 0.0, 1.0, 5).unwrap();
    assert_eq!(g.best, Some(2));
    assert_eq!(g.x_min(), Some(0.5));
    let g = grid_search(|_| f64::INFINITY, 0.0, 1.0, 3).unwrap();
    assert_eq!(g.best, None);
}
