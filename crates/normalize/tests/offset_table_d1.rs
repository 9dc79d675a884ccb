//! Acceptance 3: BWON with the built-in table D.1 on a flexion series
//! gives the values computed by hand at tabulated and interpolated angles.

use msk_normalize::bodyweight::bwon_per_instant;
use msk_normalize::table::{OffsetTable, OutOfRange};

#[test]
fn offsets_by_hand() {
    let t = OffsetTable::thesis_d1();
    // (angle, b by hand); 44 deg lies in the 40-50 segment:
    // -334.4 + 0.4 (-414.1 + 334.4) = -366.28.
    let cases = [
        (0.0, 4.4),
        (40.0, -334.4),
        (44.0, -366.28),
        (50.0, -414.1),
        (37.5, -313.9),  // -252.4 + 0.75 (-82.0)
        (68.0, -513.04), // -476.4 + 0.8 (-45.8)
        (95.0, -654.5),  // -611.4 + 0.5 (-86.2)
        (105.0, -699.5), // -697.6 + 0.5 (-3.8)
        (115.0, -646.2), // -701.4 + 0.5 (110.4)
        (120.0, -591.0),
    ];
    for (angle, b) in cases {
        let got = t.offset_at(angle, OutOfRange::Error).unwrap();
        assert!((got - b).abs() < 1e-12, "{angle} deg: {got} vs {b}");
    }
}

#[test]
fn bwon_of_a_flexion_series() {
    let t = OffsetTable::thesis_d1();
    let angles = [0.0, 10.0, 44.0, 68.0, 120.0];
    let forces = [500.0, 800.0, 1500.0, 1900.0, 1700.0];
    let bw = 700.0;
    let b = t.offsets_at(&angles, OutOfRange::Error).unwrap();
    let yn = bwon_per_instant(&forces, bw, &b).unwrap();
    let by_hand = [
        (500.0 - 4.4) / 700.0,
        (800.0 + 90.9) / 700.0,
        (1500.0 + 366.28) / 700.0,
        (1900.0 + 513.04) / 700.0,
        (1700.0 + 591.0) / 700.0,
    ];
    for (i, (g, w)) in yn.iter().zip(by_hand).enumerate() {
        assert!((g - w).abs() < 1e-12, "instant {i}: {g} vs {w}");
    }
}

#[test]
fn angles_outside_the_table() {
    let t = OffsetTable::thesis_d1();
    let e = t.offset_at(-2.0, OutOfRange::Error).unwrap_err();
    assert!(e.to_string().contains("outside the table"), "{e}");
    assert_eq!(t.offset_at(-2.0, OutOfRange::Clamp).unwrap(), 4.4);
    assert_eq!(t.offset_at(130.0, OutOfRange::Clamp).unwrap(), -591.0);
}

#[test]
fn user_table_interpolates_the_same_way() {
    let t = OffsetTable::new("mine", vec![0.0, 30.0, 90.0], vec![10.0, -50.0, -200.0]).unwrap();
    assert!((t.offset_at(60.0, OutOfRange::Error).unwrap() + 125.0).abs() < 1e-12);
}
