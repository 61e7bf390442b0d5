//! E1(z) against mpmath (30 digits) on a grid of moduli 1e-3 … 60 and
//! arguments 0 … ±3.1 rad: `tests/data/e1_mpmath.csv`.

use nalgebra::Complex;
use seda::strip::e1::e1;

#[test]
fn agrees_with_mpmath() {
    let rows = crate::common::table("e1_mpmath.csv");
    assert_eq!(rows.len(), 180);
    let mut worst = 0.0f64;
    for r in &rows {
        let &[x, y, er, ei] = r.as_slice() else {
            panic!("row {r:?}: want re_z, im_z, re_e1, im_e1");
        };
        let got = e1(Complex::new(x, y));
        let want = Complex::new(er, ei);
        let rel = (got - want).norm() / want.norm();
        worst = worst.max(rel);
        assert!(
            rel < 1e-12,
            "E1({x}{y:+}i) = {got} against {want} (relative error {rel:.1e})"
        );
    }
    assert!(worst < 1e-12);
}
