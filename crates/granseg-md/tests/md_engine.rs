//! Engine invariants: validate() during runs, conservation laws, error messages.

use granseg_md::setup::{Drive, DriveKind, ImpuritySpec, Wall, WallKind, Walls, Xi2Rule};
use granseg_md::{MdError, Setup, System};

fn run_validated<const D: usize>(setup: &Setup, steps: usize, dt: f64) -> System<D> {
    let mut s = System::<D>::new(setup).unwrap();
    s.validate().unwrap();
    for k in 1..=steps {
        s.run_until(k as f64 * dt).unwrap();
        s.validate().unwrap();
    }
    s
}

#[test]
fn elastic_box_conserves_energy_and_momentum_3d() {
    let setup = Setup::periodic(3, 500, 0.3, 1.0, 7);
    let s0 = System::<3>::new(&setup).unwrap();
    let h0 = s0.homogeneous();
    let s = run_validated::<3>(&setup, 20, 0.25);
    let h = s.homogeneous();
    assert!(s.counters().collisions > 10_000, "{:?}", s.counters());
    let rel = (h.kinetic_energy - h0.kinetic_energy).abs() / h0.kinetic_energy;
    assert!(rel < 1e-10, "energy drift {rel}");
    for a in 0..3 {
        assert!(h.momentum[a].abs() < 1e-9, "momentum {:?}", h.momentum);
    }
}

#[test]
fn elastic_box_conserves_energy_and_momentum_2d() {
    let setup = Setup::periodic(2, 400, 0.4, 1.0, 3);
    let s0 = System::<2>::new(&setup).unwrap();
    let h0 = s0.homogeneous();
    let s = run_validated::<2>(&setup, 20, 0.25);
    let h = s.homogeneous();
    assert!(s.counters().collisions > 2_000);
    let rel = (h.kinetic_energy - h0.kinetic_energy).abs() / h0.kinetic_energy;
    assert!(rel < 1e-10, "energy drift {rel}");
    assert!(h.momentum.iter().all(|p| p.abs() < 1e-9));
}

#[test]
fn mixture_with_walls_and_thermostat_stays_valid() {
    let mut setup = Setup::periodic(3, 600, 0.1, 0.8, 11);
    setup.system.h = Some(12.0);
    setup.impurity = vec![
        ImpuritySpec {
            mu: 2.0,
            omega: 1.5,
            alpha0: 0.7,
            number: 20,
        },
        ImpuritySpec {
            mu: 0.5,
            omega: 0.8,
            alpha0: 0.9,
            number: 20,
        },
    ];
    setup.system.alpha_impurity_impurity = Some(0.9);
    let wall = Wall {
        kind: WallKind::Thermal,
        temperature: 1.0,
        velocity: 0.5,
    };
    setup.walls = Some(Walls {
        lower: wall,
        upper: Wall {
            kind: WallKind::Thermal,
            temperature: 2.0,
            velocity: -0.5,
        },
    });
    setup.drive = Drive {
        kind: DriveKind::WhiteNoise,
        rule: Xi2Rule::LocalBalance,
        ..Drive::default()
    };
    setup.sampling.slabs = 6;
    let mut s = System::<3>::new(&setup).unwrap();
    s.start_sampling();
    for k in 1..=10 {
        s.run_until(k as f64 * 0.5).unwrap();
        s.validate().unwrap();
    }
    s.end_block();
    assert!(s.counters().wall > 0 && s.counters().kicks > 0);
    let series = s.series().unwrap();
    assert_eq!(series.blocks.len(), 1);
    assert_eq!(series.blocks[0].fields["n"].len(), 6);
}

#[test]
fn specular_walls_conserve_energy_when_elastic() {
    let mut setup = Setup::periodic(2, 300, 0.3, 1.0, 5);
    setup.system.h = Some(15.0);
    let wall = Wall {
        kind: WallKind::Specular,
        temperature: 1.0,
        velocity: 0.0,
    };
    setup.walls = Some(Walls {
        lower: wall,
        upper: wall,
    });
    let e0 = System::<2>::new(&setup)
        .unwrap()
        .homogeneous()
        .kinetic_energy;
    let s = run_validated::<2>(&setup, 10, 0.5);
    let e = s.homogeneous().kinetic_energy;
    assert!(((e - e0) / e0).abs() < 1e-10);
    assert!(s.counters().wall > 0);
}

#[test]
fn bad_input_names_key_and_range() {
    let mut setup = Setup::periodic(3, 100, 0.1, 1.3, 1);
    let e = System::<3>::new(&setup).unwrap_err().to_string();
    assert!(
        e.contains("system.alpha = 1.3") && e.contains("(0, 1]"),
        "{e}"
    );
    setup.system.alpha = 0.9;
    setup.system.phi = 0.6;
    let e = System::<3>::new(&setup).unwrap_err().to_string();
    assert!(e.contains("system.phi"), "{e}");
    // a packing the lattice cannot reach (big impurities)
    let mut setup = Setup::periodic(3, 1000, 0.45, 0.9, 1);
    setup.impurity = vec![ImpuritySpec {
        mu: 1.0,
        omega: 1.3,
        alpha0: 0.9,
        number: 10,
    }];
    setup.system.alpha_impurity_impurity = Some(0.9);
    let e = System::<3>::new(&setup).unwrap_err();
    assert!(matches!(e, MdError::Packing { .. }), "{e}");
    let setup = Setup::periodic(3, 100, 0.1, 0.9, 1);
    let e = System::<2>::new(&setup).unwrap_err().to_string();
    assert!(e.contains("system.d"), "{e}");
}

#[test]
fn checkpoint_resume_is_bit_identical() {
    let mut setup = Setup::periodic(3, 400, 0.2, 0.8, 9);
    setup.drive = Drive {
        kind: DriveKind::WhiteNoise,
        rule: Xi2Rule::LocalBalance,
        ..Drive::default()
    };
    setup.sampling.slabs = 4;
    let mut a = System::<3>::new(&setup).unwrap();
    a.start_sampling();
    a.run_until(2.0).unwrap();
    let json = serde_json::to_string(&a.state()).unwrap();
    let st: granseg_md::State = serde_json::from_str(&json).unwrap();
    let mut b = System::<3>::from_state(&st).unwrap();
    b.validate().unwrap();
    a.run_until(4.0).unwrap();
    b.run_until(4.0).unwrap();
    a.end_block();
    b.end_block();
    for i in 0..a.len() {
        assert_eq!(a.position(i), b.position(i), "particle {i}");
        assert_eq!(a.velocity(i), b.velocity(i));
    }
    assert_eq!(a.counters(), b.counters());
    assert_eq!(a.series(), b.series());
}

/// Strongly inelastic dense cooling without the TC model collapses: the run
/// must stop with a clear error (runaway of the event rate, or stalled time),
/// never hang. With the TC model the same run proceeds and reports its TC
/// fraction.
#[test]
fn inelastic_collapse_is_detected_and_tc_model_prevents_it() {
    let mut setup = Setup::periodic(2, 1000, 0.4, 0.05, 2);
    setup.numerics.t_c = 0.0;
    setup.numerics.max_rate_factor = 20.0;
    let mut s = System::<2>::new(&setup).unwrap();
    let tau = s.mean_free_time();
    let mut err = None;
    for k in 1..=200 {
        if let Err(e) = s.run_until(k as f64 * 10.0 * tau) {
            err = Some(e);
            break;
        }
    }
    let e = err.expect("collapse expected without the TC model");
    let msg = e.to_string();
    assert!(
        matches!(e, MdError::Runaway { .. } | MdError::Stalled { .. }),
        "{msg}"
    );
    println!("without TC: {msg}");
    setup.numerics.t_c = 1e-3;
    let mut s = System::<2>::new(&setup).unwrap();
    s.run_until(s.time() + 200.0 * tau).unwrap();
    s.validate().unwrap();
    println!(
        "with TC: fraction {:.3e} of {} collisions",
        s.tc_fraction(),
        s.counters().collisions
    );
    assert!(s.tc_fraction() > 0.0);
}

#[test]
fn run_events_handles_thermostat_kicks() {
    let mut setup = Setup::periodic(3, 500, 0.1, 0.9, 4);
    setup.drive = Drive {
        kind: DriveKind::WhiteNoise,
        rule: Xi2Rule::LocalBalance,
        ..Drive::default()
    };
    let mut s = System::<3>::new(&setup).unwrap();
    s.run_events(50_000).unwrap();
    s.validate().unwrap();
    assert!(s.counters().kicks > 10, "{:?}", s.counters());
}

/// A small dilute Case II slab: sheared thermal walls, speeds found by feedback.
fn case_ii_setup(alpha: f64, wall_speed: Option<f64>) -> Setup {
    let mut setup = Setup::periodic(3, 1000, 0.01, alpha, 21);
    setup.system.h = Some(150.0);
    let wall = |t| Wall {
        kind: WallKind::Thermal,
        temperature: t,
        velocity: 0.0,
    };
    setup.walls = Some(Walls {
        lower: wall(1.0),
        upper: wall(2.0),
    });
    setup.drive = Drive {
        kind: DriveKind::CaseIi,
        wall_speed,
        ..Drive::default()
    };
    setup.sampling.slabs = 15;
    setup.sampling.monitor_interval = 2.0;
    setup.sampling.transient = 10.0;
    setup.sampling.transient_max = 30.0;
    setup
}

#[test]
fn case_ii_feedback_moves_then_freezes_the_wall_speed() {
    let setup = case_ii_setup(0.7, None);
    let mut s = System::<3>::new(&setup).unwrap();
    let tau = s.mean_free_time();
    let [l0, u0] = s.wall_speeds();
    assert!(u0 > 0.0 && l0 == -u0, "initial speeds {l0} {u0}");
    assert!(s.wall_feedback_active());
    let mut k = 0;
    while !s.steady_state().steady {
        k += 1;
        s.run_until(k as f64 * tau).unwrap();
    }
    s.validate().unwrap();
    let st = s.steady_state();
    assert!(st.time_mft >= 10.0 && st.time_mft <= 31.0, "{st:?}");
    let h = s.monitor_history().to_vec();
    assert!(h.len() >= 5, "{} monitor records", h.len());
    assert!(
        h.iter().all(|r| r.energy > 0.0 && r.heating_ratio > 0.0),
        "{h:?}"
    );
    // the controller changed U, and saw the bulk balance of every interval
    assert!(h.iter().any(|r| r.wall_speed != u0));
    let c = s.shear_control().unwrap();
    assert_eq!(c.records.len(), h.len());
    assert!(c.records.iter().all(|r| r.balance.is_some()), "{c:?}");
    assert_eq!(
        c.settings.relax_time,
        granseg_analysis::shear_control::thermal_diffusion_time(
            granseg_core::Dimension::Three,
            1000.0 / s.volume(),
            150.0,
        )
    );
    s.start_sampling();
    assert!(!s.wall_feedback_active());
    let c = s.shear_control().unwrap();
    assert!(c.is_frozen());
    let frozen = c.wall_speed;
    assert_eq!(s.wall_speeds(), [-frozen, frozen]);
    s.run_until(s.time() + 5.0 * tau).unwrap();
    s.end_block();
    assert_eq!(s.wall_speeds(), [-frozen, frozen]);
    assert_eq!(s.monitor_history().len(), h.len(), "monitor stopped");
    let b = &s.series().unwrap().blocks[0];
    assert!(b.fields["ux"][14] > b.fields["ux"][0], "shear flow");
}

#[test]
fn case_ii_checkpoint_resume_is_bit_identical() {
    let setup = case_ii_setup(0.8, None);
    let mut a = System::<3>::new(&setup).unwrap();
    let tau = a.mean_free_time();
    a.run_until(7.0 * tau).unwrap();
    let json = serde_json::to_string(&a.state()).unwrap();
    let st: granseg_md::State = serde_json::from_str(&json).unwrap();
    let mut b = System::<3>::from_state(&st).unwrap();
    b.validate().unwrap();
    for s in [&mut a, &mut b] {
        s.run_until(13.0 * tau).unwrap();
        s.start_sampling();
        s.run_until(16.0 * tau).unwrap();
        s.end_block();
    }
    assert_eq!(a.wall_speeds(), b.wall_speeds());
    assert_eq!(a.monitor_history(), b.monitor_history());
    assert_eq!(a.counters(), b.counters());
    assert_eq!(a.series(), b.series());
}

#[test]
fn case_ii_given_and_elastic_wall_speeds() {
    let s = System::<3>::new(&case_ii_setup(0.8, Some(1.5))).unwrap();
    assert_eq!(s.wall_speeds(), [-1.5, 1.5]);
    assert!(!s.wall_feedback_active());
    let s = System::<3>::new(&case_ii_setup(1.0, None)).unwrap();
    assert_eq!(s.wall_speeds(), [0.0, 0.0]);
    // bad input: case_ii needs thermal walls without their own speed
    let mut bad = case_ii_setup(0.8, None);
    bad.walls.as_mut().unwrap().upper.velocity = 1.0;
    let e = System::<3>::new(&bad).unwrap_err().to_string();
    assert!(e.contains("walls.upper.velocity"), "{e}");
    let mut bad = case_ii_setup(0.8, None);
    bad.walls = None;
    let e = System::<3>::new(&bad).unwrap_err().to_string();
    assert!(e.contains("walls"), "{e}");
    let mut bad = case_ii_setup(0.8, None);
    bad.drive.feedback_gain = 3.0;
    let e = System::<3>::new(&bad).unwrap_err().to_string();
    assert!(
        e.contains("drive.feedback_gain") && e.contains("(0, 2]"),
        "{e}"
    );
    // the DSMC keys of the wall-speed search
    let mut good = case_ii_setup(0.8, None);
    good.drive.hold_time = Some(40.0);
    let s = System::<3>::new(&good).unwrap();
    let c = s.shear_control().unwrap();
    assert_eq!(c.settings.hold_time, 40.0 * s.mean_free_time());
    assert_eq!(c.settings.tol, 0.002);
    let mut bad = case_ii_setup(0.8, None);
    bad.drive.hold_time = Some(-1.0);
    let e = System::<3>::new(&bad).unwrap_err().to_string();
    assert!(e.contains("drive.hold_time") && e.contains("> 0"), "{e}");
    let mut bad = case_ii_setup(0.8, None);
    bad.drive.balance_tol = 0.0;
    let e = System::<3>::new(&bad).unwrap_err().to_string();
    assert!(e.contains("drive.balance_tol") && e.contains("> 0"), "{e}");
    let mut bad = case_ii_setup(0.8, None);
    bad.sampling.transient_max = 1.0;
    let e = System::<3>::new(&bad).unwrap_err().to_string();
    assert!(e.contains("sampling.transient_max"), "{e}");
}
