//! Sections by Ursell–Tasai multipoles against published values:
//! a heaving semicircle against Vugts (1968), `tests/data/vugts_semicircle_heave.csv`.

use seda::strip::multipole::HeaveSolver;
use seda::strip::section::Mapping;
use std::f64::consts::PI;

/// Vugts' analytical (Ursell) curves were read off a plot: ~1–2 % reading
/// error, hence the 2 % tolerance and ξ ≤ 2 (where the damping is still
/// large enough to read).
#[test]
fn heaving_semicircle_matches_vugts() {
    let (rho, g, r) = (1000.0, 9.81, 0.5);
    let map = Mapping::from_coefficients(r, &[]).unwrap();
    let solver = HeaveSolver::for_mapping(&map);
    let norm = rho * PI * r * r / 2.0;
    let table = crate::common::table("vugts_semicircle_heave.csv");
    assert_eq!(table.len(), 9);
    for row in &table {
        let &[xi, c, b, abar] = row.as_slice() else {
            panic!("row {row:?}: want xi, c, b, abar");
        };
        let omega = (xi * g / r).sqrt();
        let s = solver.solve(omega, rho, g).unwrap();
        let cc = s.added_mass / norm;
        let bb = s.damping * (r / g).sqrt() / norm;
        assert!((cc / c - 1.0).abs() < 0.02, "ξ {xi}: C {cc} vs {c}");
        // at ξ = 2 the damping has fallen to a quarter of its peak and
        // the plot reading is coarser: 3 %
        let tol = if xi > 1.75 { 0.03 } else { 0.02 };
        assert!((bb / b - 1.0).abs() < tol, "ξ {xi}: b* {bb} vs {b}");
        assert!(
            (s.wave_ratio / abar - 1.0).abs() < 0.02,
            "ξ {xi}: Ā {} vs {abar}",
            s.wave_ratio
        );
        assert!(s.energy_error < 2e-3 && s.residual < 1e-3, "{s:?}");
    }
}
