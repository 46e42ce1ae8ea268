use super::*;

#[test]
fn minimum_inside_converges() {
    let s = fminbound(|x| (x - 0.7).powi(2), 0.0, 2.0, FminboundOptions::default()).unwrap();
    assert_eq!(s.status, Status::Converged);
    assert!((s.x - 0.7).abs() < 1e-5);
}

#[test]
fn minimum_outside_is_on_boundary_not_converged() {
    let s = fminbound(|x| x, 1.0, 2.0, FminboundOptions::default()).unwrap();
    assert_eq!(s.status, Status::OnBoundary);
    assert!(!s.status.is_success());
    let s = fminbound(|x| -x, 1.0, 2.0, FminboundOptions::default()).unwrap();
    assert_eq!(s.status, Status::OnBoundary);
}

#[test]
fn nan_is_reported() {
    let s = fminbound(|_| f64::NAN, 0.0, 1.0, FminboundOptions::default()).unwrap();
    assert_eq!(s.status, Status::NotANumber);
    let s = brentq(
        |x| if x > 0.3 { f64::NAN } else { x - 0.5 },
        0.0,
        1.0,
        BrentqOptions::default(),
    )
    .unwrap();
    assert_eq!(s.status, Status::NotANumber);
}

#[test]
fn max_evaluations_is_reported() {
    let o = FminboundOptions {
        xatol: 1e-12,
        max_evaluations: 3,
    };
    let s = fminbound(|x| (x - 0.3).powi(2), 0.0, 1.0, o).unwrap();
    assert_eq!((s.status, s.evaluations), (Status::MaxEvaluations, 3));
}

#[test]
fn root_without_sign_change_is_reported() {
    let s = brentq(|x| x * x + 1.0, -1.0, 1.0, BrentqOptions::default()).unwrap();
    assert_eq!(s.status, Status::NoSignChange);
    let s = brentq(|x| x, 0.0, 1.0, BrentqOptions::default()).unwrap();
    assert_eq!(s.status, Status::OnBoundary);
}

#[test]
fn bad_brackets_are_errors() {
    let o = FminboundOptions::default();
    assert!(fminbound(|x| x, 1.0, 1.0, o).is_err());
    assert!(fminbound(|x| x, 2.0, 1.0, o).is_err());
    assert!(fminbound(|x| x, f64::NAN, 1.0, o).is_err());
    assert!(brentq(|x| x, 0.0, f64::INFINITY, BrentqOptions::default()).is_err());
    assert!(
        BoundedMinimizer::new(
            0.0,
            1.0,
            FminboundOptions {
                xatol: 0.0,
                max_evaluations: 5
            }
        )
        .is_err()
    );
}

#[test]
fn stopping_keeps_the_best_point() {
    let mut m = BoundedMinimizer::new(0.0, 1.0, FminboundOptions::default()).unwrap();
    let Ask::Evaluate(x0) = m.start() else {
        panic!("a minimiser starts by asking")
    };
    let _ = m.tell((x0 - 0.2).powi(2));
    let s = m.stop();
    assert_eq!((s.x, s.status), (x0, Status::StoppedEarly));
    assert_eq!(m.tell(0.0), Ask::Done(s));
}

/// Both of Brent's methods are driven through the one trait, and give what their functions
/// give (`solve` is what `fminbound` and `brentq` call).
#[test]
fn one_driver_for_both_solvers() {
    let f = |x: f64| (x - 0.3).powi(2);
    let mut m = BoundedMinimizer::new(0.0, 1.0, FminboundOptions::default()).unwrap();
    let by_trait = solve(&mut m, f);
    assert_eq!(
        by_trait,
        fminbound(f, 0.0, 1.0, FminboundOptions::default()).unwrap()
    );
    assert!((by_trait.x - 0.3).abs() < 1e-5);
    let g = |x: f64| x * x - 0.25;
    let mut r = RootFinder::new(0.0, 1.0, g(0.0), g(1.0), BrentqOptions::default()).unwrap();
    let root = solve(&mut r, g);
    assert_eq!(root, brentq(g, 0.0, 1.0, BrentqOptions::default()).unwrap());
    assert!((root.x - 0.5).abs() < 1e-12 && root.status == Status::Converged);
    // No sign change: decided before any evaluation.
    let r = RootFinder::new(0.0, 1.0, 1.0, 2.0, BrentqOptions::default()).unwrap();
    assert!(matches!(r.start(), Ask::Done(s) if s.status == Status::NoSignChange));
}
