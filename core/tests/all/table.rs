use proptest::prelude::*;
use tailless_core::TableError;
use tailless_core::error::AxisId;
use tailless_core::table::{Axis, Grid1, Grid2};

#[test]
fn axis_rejects_bad_points() {
    assert_eq!(
        Axis::<4>::try_new(&[1.0]),
        Err(TableError::TooFewPoints { len: 1 })
    );
    assert_eq!(
        Axis::<4>::try_new(&[0.0, 1.0, 1.0]),
        Err(TableError::NotIncreasing { index: 2 })
    );
    assert_eq!(
        Axis::<4>::try_new(&[0.0, 2.0, 1.0]),
        Err(TableError::NotIncreasing { index: 2 })
    );
    assert_eq!(
        Axis::<4>::try_new(&[0.0, f32::NAN as _]),
        Err(TableError::NonFinite { index: 1 })
    );
    assert_eq!(
        Axis::<2>::try_new(&[0.0, 1.0, 2.0]),
        Err(TableError::CapacityExceeded {
            len: 3,
            capacity: 2
        })
    );
}

#[test]
fn linear_interpolation_hits_points_and_midpoints() {
    let g = Grid1::<8>::try_new(&[0.0, 1.0, 3.0], &[10.0, 20.0, 0.0]).unwrap();
    assert_eq!(g.interpolate(0.0).unwrap(), 10.0);
    assert_eq!(g.interpolate(0.5).unwrap(), 15.0);
    assert_eq!(g.interpolate(1.0).unwrap(), 20.0);
    assert_eq!(g.interpolate(2.0).unwrap(), 10.0);
    assert_eq!(g.interpolate(3.0).unwrap(), 0.0);
    assert_eq!(
        g.interpolate(3.5),
        Err(TableError::OutOfDomain {
            axis: AxisId::X,
            value: 3.5,
            min: 0.0,
            max: 3.0
        })
    );
    assert_eq!(
        g.interpolate(f32::NAN as _),
        Err(TableError::NonFiniteQuery { axis: AxisId::X })
    );
}

#[test]
fn inverse_on_monotone_rows_only() {
    let up = Grid1::<8>::try_new(&[0.0, 1.0, 3.0], &[0.0, 2.0, 4.0]).unwrap();
    assert_eq!(up.inverse(3.0).unwrap(), 2.0);
    assert_eq!(up.inverse(0.0).unwrap(), 0.0);
    assert_eq!(up.inverse(4.0).unwrap(), 3.0);
    assert_eq!(
        up.inverse(5.0),
        Err(TableError::TargetOutOfRange {
            target: 5.0,
            min: 0.0,
            max: 4.0
        })
    );
    let down = Grid1::<8>::try_new(&[0.0, 1.0, 2.0], &[9.0, 5.0, 1.0]).unwrap();
    assert_eq!(down.inverse(7.0).unwrap(), 0.5);
    let bump = Grid1::<8>::try_new(&[0.0, 1.0, 2.0], &[0.0, 5.0, 1.0]).unwrap();
    assert_eq!(bump.inverse(2.0), Err(TableError::NotMonotone));
    let flat = Grid1::<8>::try_new(&[0.0, 1.0, 2.0], &[0.0, 1.0, 1.0]).unwrap();
    assert_eq!(flat.inverse(0.5), Err(TableError::NotMonotone));
}

#[test]
fn shape_and_value_checks() {
    assert_eq!(
        Grid1::<8>::try_new(&[0.0, 1.0], &[1.0]),
        Err(TableError::ShapeMismatch {
            expected: 2,
            found: 1
        })
    );
    assert_eq!(
        Grid1::<8>::try_new(&[0.0, 1.0], &[1.0, f32::INFINITY as _]),
        Err(TableError::NonFinite { index: 1 })
    );
    assert_eq!(
        Grid2::<4, 4>::try_new(&[0.0, 1.0], &[0.0, 1.0], &[0.0; 3]),
        Err(TableError::ShapeMismatch {
            expected: 4,
            found: 3
        })
    );
}

/// z = 2x + 3y + xy, which bilinear interpolation reproduces exactly inside each cell.
fn bilinear_field() -> Grid2<8, 8> {
    let xs = [0.0, 1.0, 2.5, 4.0];
    let ys = [-1.0, 0.0, 2.0];
    let mut z = Vec::new();
    for &x in &xs {
        for &y in &ys {
            z.push(2.0 * x + 3.0 * y + x * y);
        }
    }
    Grid2::try_new(&xs, &ys, &z).unwrap()
}

#[test]
fn bilinear_interpolation_is_exact_on_a_bilinear_field() {
    let g = bilinear_field();
    for (x, y) in [(0.0, -1.0), (0.5, 0.5), (3.3, 1.7), (4.0, 2.0), (1.0, 0.0)] {
        let expected = 2.0 * x + 3.0 * y + x * y;
        assert!(
            (g.interpolate(x, y).unwrap() - expected).abs() < 1e-5,
            "{x} {y}"
        );
    }
    assert!(matches!(
        g.interpolate(4.1, 0.0),
        Err(TableError::OutOfDomain {
            axis: AxisId::X,
            ..
        })
    ));
    assert!(matches!(
        g.interpolate(1.0, 2.1),
        Err(TableError::OutOfDomain {
            axis: AxisId::Y,
            ..
        })
    ));
}

#[test]
fn inverse_y_solves_along_the_interpolated_row() {
    let g = bilinear_field();
    // At x = 1: z = 2 + 4y, monotone; z = 6 at y = 1.
    assert!((g.inverse_y(1.0, 6.0).unwrap() - 1.0).abs() < 1e-5);
    // At x = 0.5 (between rows): z = 1 + 3.5y; z = 0 at y = −2/7.
    assert!((g.inverse_y(0.5, 0.0).unwrap() + 2.0 / 7.0).abs() < 1e-5);
}

#[test]
fn a_grid_read_back_is_checked_again() {
    use tailless_core::LoadError;
    use tailless_core::table::read::Reader;
    let g = bilinear_field();
    let bytes = postcard::to_allocvec(&g).unwrap();
    // Read into storage that held another table: every point is replaced.
    let mut back = Grid2::<8, 8>::try_new(&[0.0, 1.0], &[0.0, 1.0], &[1.0; 4]).unwrap();
    let mut r = Reader::new(&bytes);
    back.read_into(&mut r, "field").unwrap();
    r.finish().unwrap();
    assert_eq!(back, g);
    // An axis whose points were swapped in transit is rejected, not trusted.
    let a = Axis::<4>::try_new(&[0.0, 1.0]).unwrap();
    let mut bytes = postcard::to_allocvec(&a).unwrap();
    let n = bytes.len();
    bytes[1..n].rotate_left(core::mem::size_of::<tailless_core::Real>());
    let mut into = a.clone();
    assert_eq!(
        into.read_into(&mut Reader::new(&bytes), "x"),
        Err(LoadError::Table {
            table: "x",
            error: TableError::NotIncreasing { index: 1 }
        })
    );
    // More points than the storage holds: named, with both counts.
    let wide = Axis::<8>::try_new(&[0.0, 1.0, 2.0, 3.0, 4.0]).unwrap();
    let bytes = postcard::to_allocvec(&wide).unwrap();
    assert_eq!(
        into.read_into(&mut Reader::new(&bytes), "x"),
        Err(LoadError::Table {
            table: "x",
            error: TableError::CapacityExceeded {
                len: 5,
                capacity: 4
            }
        })
    );
    // Cut short: a bundle error, not a table error.
    let bytes = postcard::to_allocvec(&g).unwrap();
    assert_eq!(
        back.read_into(&mut Reader::new(&bytes[..bytes.len() - 1]), "field"),
        Err(LoadError::Bundle(tailless_core::BundleError::Payload))
    );
}

proptest! {
    /// Linear interpolation stays within the bracketing values, and inverting a
    /// monotone row returns the abscissa it came from.
    #[test]
    fn interpolation_bounded_and_inverse_round_trips(
        steps in proptest::collection::vec(0.01f64..10.0, 2..16),
        rises in proptest::collection::vec(0.01f64..10.0, 16),
        t in 0.0f64..1.0,
    ) {
        let mut xs = vec![0.0];
        for s in &steps { xs.push(xs.last().unwrap() + s); }
        let mut ys = vec![-5.0];
        for r in rises.iter().take(xs.len() - 1) { ys.push(ys.last().unwrap() + r); }
        let xs: Vec<_> = xs.iter().map(|&v| v as tailless_core::Real).collect();
        let ys: Vec<_> = ys.iter().map(|&v| v as tailless_core::Real).collect();
        let g = Grid1::<16>::try_new(&xs, &ys).unwrap();
        let x = xs[0] + (t as tailless_core::Real) * (xs[xs.len() - 1] - xs[0]);
        let y = g.interpolate(x).unwrap();
        prop_assert!(y >= ys[0] && y <= ys[ys.len() - 1]);
        let back = g.inverse(y).unwrap();
        let span = f64::from(xs[xs.len() - 1]);
        prop_assert!((f64::from(back) - f64::from(x)).abs() <= 1e-4 * span.max(1.0), "{back} vs {x}");
    }
}
