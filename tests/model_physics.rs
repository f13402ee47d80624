//! Physics properties of the embedded model: energy balance, constraints, convergence order,
//! mirror symmetry, the closed-form glide, and the example plan's regime.

use skater::model::example::SteadyStraight;
use skater::model::series::Series;
use skater::model::summary::simpson;
use skater::model::{Run, Sample, Side, StrokePlan, Summary, simulate};

fn example() -> StrokePlan {
    SteadyStraight::default().plan()
}

fn with_dt(mut plan: StrokePlan, dt: f64) -> StrokePlan {
    plan.dt = dt;
    plan
}

/// The example with a varying heading and a non-zero `u`, so every term of ṙ and r̈ is active.
fn wobbly(alpha: f64) -> StrokePlan {
    let mut plan = example();
    plan.params.alpha = alpha;
    for s in &mut plan.strokes {
        s.theta.b[0] = 0.03;
        s.theta.a[1] = -0.01;
        s.u = Series {
            a: [0.05, 0.0, 0.01, 0.0, 0.0],
            ..Series::constant(0.02)
        };
    }
    plan
}

fn run(plan: &StrokePlan) -> Run {
    simulate(plan).expect("plan simulates")
}

fn assert_energy_balance(plan: &StrokePlan, label: &str) {
    let run = run(&with_dt(plan.clone(), 0.001));
    for k in 0..run.strokes.len() {
        let interval: Vec<&Sample> = run.stroke_interval(k).collect();
        let t: Vec<f64> = interval.iter().map(|s| s.t).collect();
        let net: Vec<f64> = interval.iter().map(|s| s.p_h - s.p_w).collect();
        let (first, last) = (interval[0], interval[interval.len() - 1]);
        let delta = (last.ke + last.pe) - (first.ke + first.pe);
        let residual = delta - simpson(&t, &net);
        assert!(
            residual.abs() < 1e-3,
            "{label}: stroke {k}: Δ(ke+pe) = {delta} J, ∫(p_h-p_w) = {} J",
            simpson(&t, &net)
        );
        let work: Vec<f64> = interval.iter().map(|s| s.p_h).collect();
        assert!(
            simpson(&t, &work) > 100.0,
            "{label}: stroke {k}: the leg does real work"
        );
    }
}

#[test]
fn energy_balance_holds_over_every_stroke() {
    assert_energy_balance(&example(), "example");
    let mut heavy_skates = example();
    heavy_skates.params.alpha = 0.3;
    assert_energy_balance(&heavy_skates, "alpha 0.3");
    assert_energy_balance(&wobbly(0.0), "wobbly");
    assert_energy_balance(&wobbly(0.3), "wobbly alpha 0.3");
}

/// Outward lateral unit vector, written out independently of the model code.
fn n_out(side: Side, theta: f64) -> (f64, f64) {
    match side {
        Side::Left => (-theta.cos(), -theta.sin()),
        Side::Right => (theta.cos(), -theta.sin()),
    }
}

#[test]
fn skate_stays_on_the_ice_without_lateral_slip() {
    for plan in [example(), wobbly(0.3)] {
        let run = run(&plan);
        for s in &run.samples {
            let (nx, ny) = n_out(s.side, s.theta);
            let slip = nx * s.vx_s + ny * s.vy_s;
            assert!(slip.abs() < 1e-9, "t = {}: lateral slip {slip} m/s", s.t);
            assert!(s.z_s.abs() < 1e-12, "t = {}: z_S = {}", s.t, s.z_s);
            // The skate position is (1.4.5) as the spec corrects it.
            let (sin, cos) = s.theta.sin_cos();
            let (x, y) = match s.side {
                Side::Left => (s.x_b + s.u * sin - s.v * cos, s.y_b - s.u * cos - s.v * sin),
                Side::Right => (s.x_b - s.u * sin + s.v * cos, s.y_b - s.u * cos - s.v * sin),
            };
            assert!((x - s.x_s).abs() < 1e-12 && (y - s.y_s).abs() < 1e-12);
        }
    }
}

fn end_position(plan: &StrokePlan, dt: f64) -> (f64, f64) {
    let run = run(&with_dt(plan.clone(), dt));
    let last = run.samples.last().unwrap();
    assert!((last.t - plan.t_end()).abs() < 1e-9);
    (last.x_b, last.y_b)
}

#[test]
fn rk4_converges_at_fourth_order() {
    for plan in [example(), wobbly(0.3)] {
        let reference = end_position(&plan, 0.0025);
        let error = |dt| {
            let (x, y) = end_position(&plan, dt);
            (x - reference.0).hypot(y - reference.1)
        };
        let (coarse, fine) = (error(0.04), error(0.02));
        let ratio = coarse / fine;
        assert!(
            (12.0..=20.0).contains(&ratio),
            "errors {coarse:e} m and {fine:e} m: ratio {ratio}"
        );
    }
}

#[test]
fn swapping_sides_mirrors_the_motion() {
    let plan = wobbly(0.3);
    let (a, b) = (run(&plan), run(&plan.mirrored()));
    assert_eq!(a.samples.len(), b.samples.len());
    let close = |p: f64, q: f64| (p - q).abs() <= 1e-9 * (1.0 + p.abs());
    for (l, r) in a.samples.iter().zip(&b.samples) {
        assert_eq!(l.side.other(), r.side);
        let mirrored = [
            (l.x_b, -r.x_b),
            (l.vx_b, -r.vx_b),
            (l.x_s, -r.x_s),
            (l.f_leg_x, -r.f_leg_x),
            (l.heading_b, -r.heading_b),
        ];
        let kept = [
            (l.y_b, r.y_b),
            (l.z_b, r.z_b),
            (l.vy_b, r.vy_b),
            (l.y_s, r.y_s),
            (l.lambda_lat, r.lambda_lat),
            (l.lambda_n, r.lambda_n),
            (l.f_n, r.f_n),
            (l.lean_deg, r.lean_deg),
            (l.f_leg_y, r.f_leg_y),
            (l.f_leg_z, r.f_leg_z),
            (l.p_h, r.p_h),
            (l.p_h_abs, r.p_h_abs),
            (l.p_w, r.p_w),
            (l.ke, r.ke),
        ];
        for (p, q) in mirrored.into_iter().chain(kept) {
            assert!(close(p, q), "t = {}: {p} vs {q}", l.t);
        }
    }
}

#[test]
fn pure_glide_follows_the_closed_form_deceleration() {
    let mut plan = example();
    plan.params.alpha = 0.0;
    plan.initial = skater::model::plan::Initial {
        x: 0.0,
        y: 0.0,
        vx: 0.0,
        vy: 9.0,
    };
    for (k, s) in plan.strokes.iter_mut().enumerate() {
        s.t0 = k as f64 * 2.0;
        s.duration = 2.0;
        s.u = Series::constant(0.05);
        s.v = Series::constant(0.2);
        s.w = Series::constant(1.0);
        s.theta = Series::constant(0.0);
    }
    let p = plan.params;
    // m dv/dt = -(k1 v² + μ m g)  ⇒  v(t) = √(a/b) tan(atan(v0 √(b/a)) - √(ab) t),
    // a = μ g, b = k1 / m.
    let (a, b) = (p.mu * p.g, p.k1 / p.mass);
    let v0 = plan.initial.vy;
    let exact = |t: f64| (a / b).sqrt() * ((v0 * (b / a).sqrt()).atan() - (a * b).sqrt() * t).tan();
    let run = run(&plan);
    let last = run.samples.last().unwrap();
    assert!(
        last.vy_b < 0.75 * v0,
        "the glide decelerates: {}",
        last.vy_b
    );
    for s in &run.samples {
        assert!(
            (s.vy_b - exact(s.t)).abs() < 1e-6,
            "t = {}: {} vs {}",
            s.t,
            s.vy_b,
            exact(s.t)
        );
        assert!(s.vx_b.abs() < 1e-12 && s.lambda_lat.abs() < 1e-9);
        assert!((s.lambda_n - p.mass * p.g).abs() < 1e-9);
    }
    for st in &run.strokes {
        assert!(st.transition_loss.unwrap_or(0.0).abs() < 1e-9);
    }
}

#[test]
fn example_plan_lands_in_the_thesis_regime() {
    let asset = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/steady-straight.json"
    ))
    .expect("bundled example plan");
    let plan = StrokePlan::from_json(&asset).expect("valid plan");
    assert_eq!(plan, example(), "the asset is the recipe's output");
    let s = Summary::of(&run(&plan));
    let mg = plan.params.mass * plan.params.g;
    let checks = [
        (
            "mean speed - start",
            s.mean_speed - s.start_speed,
            -0.3,
            0.3,
        ),
        ("mean f_n / mg", s.mean_f_n / mg, 0.95, 1.15),
        ("peak lean [deg]", s.peak_lean_deg, 25.0, 45.0),
        ("p_w [W]", s.mean_p_w, 200.0, 260.0),
        ("p_h_abs [W]", s.mean_p_h_abs, 300.0, 420.0),
    ];
    for (name, value, lo, hi) in checks {
        assert!(
            (lo..=hi).contains(&value),
            "{name} = {value}, expected {lo}..{hi}"
        );
    }
    assert_eq!(s.strokes.len(), 6);
    for st in &s.strokes[..5] {
        let loss = st.transition_loss.expect("switch");
        assert!(
            (0.0..1.0).contains(&loss),
            "stroke {}: transition loss {loss} J",
            st.index
        );
    }
    let split = s.power_split;
    assert!((split.x + split.y + split.z - 1.0).abs() < 1e-12);
    assert!(
        split.z > 0.1,
        "vertical motion takes a real share: {split:?}"
    );
}
