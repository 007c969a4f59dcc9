//! The speed field against analytic solutions of ∂v/∂t = a∇²v + c (docs/method.md §2–§3).

use std::f64::consts::PI;

use blastfield::sim::{Field, Grid};
use glam::{Vec3, Vec4};

/// Unit cube [0, L]³ with `n` nodes per axis (faces on the cube's faces).
fn cube(n: usize, l: f32) -> Grid {
    Grid::centred(Vec3::splat(0.5 * l), 0.5 * l, n)
}

/// Wave numbers of the test mode. Unequal on purpose: for a mode with equal wave numbers the
/// Douglas splitting error cancels and the time error is third order, which would hide the
/// scheme's true (second) order.
const K: [f64; 3] = [1.0, 2.0, 3.0];

/// The Dirichlet mode sin(k₁πx/L) sin(k₂πy/L) sin(k₃πz/L).
fn mode(p: Vec3, l: f32) -> f64 {
    let s = |k: f64, x: f32| (k * PI * f64::from(x) / f64::from(l)).sin();
    s(K[0], p.x) * s(K[1], p.y) * s(K[2], p.z)
}

/// Decay rate a π² Σkᵢ² / L² of the mode under (4) with c = 0.
fn continuous_rate() -> f64 {
    f64::from(A) * PI * PI * K.iter().map(|k| k * k).sum::<f64>() / f64::from(L * L)
}

/// Max-norm error of the field against `exact(p)`, relative to max |exact|.
fn rel_error(field: &Field, exact: impl Fn(Vec3) -> f64) -> f64 {
    let g = *field.grid();
    let (mut err, mut scale) = (0.0f64, 0.0f64);
    for k in 0..g.n {
        for j in 0..g.n {
            for i in 0..g.n {
                let e = exact(g.node_position(i, j, k));
                let v = f64::from(field.speed()[g.index(i, j, k)]);
                err = err.max((v - e).abs());
                scale = scale.max(e.abs());
            }
        }
    }
    err / scale
}

fn fmt_e(xs: &[f64]) -> String {
    xs.iter()
        .map(|x| format!("{x:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn orders(errors: &[f64]) -> Vec<f64> {
    errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect()
}

const L: f32 = 1.0;
const A: f32 = 1.0;
/// End time of the space test: the mode decays to e^(−0.7), far from both 1 and round-off.
const T: f64 = 0.7 / (14.0 * PI * PI);

#[test]
fn second_order_in_space_against_the_decaying_sine_mode() {
    // r = aτ/h² fixed, so τ ∝ h² and the O(τ²) part is O(h⁴): the error measures h².
    let r = 0.1f64;
    let mut errors = Vec::new();
    for n in [17usize, 33, 65] {
        let grid = cube(n, L);
        let h = f64::from(grid.h);
        let steps = (T * f64::from(A) / (r * h * h)).round() as usize;
        let tau = T / steps as f64;
        let mut f = Field::new(grid, A, 0.0, tau as f32);
        f.set_clamp(false);
        f.set_with(|p| mode(p, L) as f32);
        for _ in 0..steps {
            f.step();
        }
        let decay = (-continuous_rate() * T).exp();
        errors.push(rel_error(&f, |p| mode(p, L) * decay));
    }
    let ord = orders(&errors);
    println!("space: errors {} orders {ord:.3?}", fmt_e(&errors));
    assert!(
        ord.iter().all(|&o| o >= 1.8),
        "orders in h {ord:?} (errors {errors:?})"
    );
}

#[test]
fn second_order_in_time_against_the_semi_discrete_mode() {
    // Against the exact solution of the space-discrete problem (the discrete Laplacian's
    // eigenvalue), the spatial error cancels and only the time error of the scheme remains.
    let n = 33;
    let grid = cube(n, L);
    let h = f64::from(grid.h);
    let lambda: f64 = K
        .iter()
        .map(|k| f64::from(A) * 4.0 / (h * h) * (k * PI * h / (2.0 * f64::from(L))).sin().powi(2))
        .sum();
    assert!((lambda / continuous_rate() - 1.0).abs() < 0.05);
    // A longer run (decay to e^-3) lifts the time error well above f32 round-off.
    let t_end = 3.0 / lambda;
    let mut errors = Vec::new();
    for steps in [4usize, 8, 16, 32] {
        let tau = t_end / steps as f64;
        let mut f = Field::new(grid, A, 0.0, tau as f32);
        f.set_clamp(false);
        f.set_with(|p| mode(p, L) as f32);
        for _ in 0..steps {
            f.step();
        }
        errors.push(rel_error(&f, |p| mode(p, L) * (-lambda * t_end).exp()));
    }
    let ord = orders(&errors);
    let r = f64::from(A) * t_end / 32.0 / (h * h);
    println!(
        "time (r from {:.1} to {r:.1}): errors {} orders {ord:.3?}",
        r * 8.0,
        fmt_e(&errors)
    );
    assert!(
        ord.iter().all(|&o| o >= 1.8),
        "orders in tau {ord:?} (errors {errors:?})"
    );
}

#[test]
fn unconditionally_stable_for_huge_mesh_ratios() {
    for r in [10.0f32, 100.0, 1000.0] {
        let grid = cube(21, L);
        let tau = r * grid.h * grid.h / A;
        for clamp in [true, false] {
            let mut f = Field::new(grid, A, 0.0, tau);
            f.set_clamp(clamp);
            f.set_sphere(50.0, 0.3);
            let l2 = |f: &Field| f.speed().iter().map(|v| f64::from(*v).powi(2)).sum::<f64>();
            let (mut last, max0) = (l2(&f), f.max_speed());
            for step in 0..200 {
                f.step();
                let now = l2(&f);
                assert!(
                    f.speed().iter().all(|v| v.is_finite()),
                    "r={r}: NaN at step {step}"
                );
                // The Douglas amplification factor is ≤ 1 in modulus for every mode: the
                // discrete L2 norm never grows (the clamp only removes mass).
                assert!(
                    now <= last * (1.0 + 1e-5),
                    "r={r} clamp={clamp}: L2 grew at {step}"
                );
                // Crank–Nicolson-type schemes overshoot a discontinuous start slightly in the
                // max norm (no maximum principle for r > 1), but stay bounded.
                let peak = f.speed().iter().fold(0.0f32, |m, v| m.max(v.abs()));
                assert!(
                    peak <= 1.25 * max0,
                    "r={r}: |v| {peak} vs the initial {max0}"
                );
                last = now;
            }
            let end = f.speed().iter().fold(0.0f32, |m, v| m.max(v.abs()));
            println!("r={r} clamp={clamp}: max |v| after 200 steps {end:.3e} (start {max0})");
            // Unclamped, the stiffest modes decay slowly for huge r (|G| → 1, as for
            // Crank–Nicolson); with the clamp their negative half-waves are cut and the field
            // dies out.
            if clamp {
                assert!(end < 0.5 * max0, "r={r}: no decay ({end})");
            }
        }
    }
}

#[test]
fn centred_blast_stays_symmetric_under_axis_swaps_and_reflections() {
    let n = 21;
    let grid = Grid::centred(Vec3::new(0.3, -1.0, 2.0), 0.6, n);
    let mut f = Field::new(grid, 0.5, -10.0, 0.01);
    f.set_sphere(60.0, 0.2);
    for _ in 0..10 {
        f.step();
    }
    let v = f.speed();
    let max = f.max_speed();
    assert!(max > 1.0, "field vanished: {max}");
    let at = |i: usize, j: usize, k: usize| v[grid.index(i, j, k)];
    let m = n - 1;
    let mut worst = 0.0f32;
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let x = at(i, j, k);
                for y in [
                    at(j, i, k),
                    at(k, j, i),
                    at(i, k, j),
                    at(m - i, j, k),
                    at(i, m - j, k),
                    at(i, j, m - k),
                ] {
                    worst = worst.max((x - y).abs());
                }
            }
        }
    }
    println!("symmetry: worst difference {:.2e} of max {max}", worst);
    assert!(worst <= 1e-6 * max * 4.0, "asymmetry {worst} vs max {max}");
}

#[test]
fn initial_sphere_boundary_and_c_term() {
    let grid = cube(21, 2.0);
    let mut f = Field::new(grid, 0.0, -5.0, 0.01);
    f.set_sphere(3.0, 0.45);
    let centre = grid.centre();
    for k in 0..grid.n {
        for j in 0..grid.n {
            for i in 0..grid.n {
                let d = (grid.node_position(i, j, k) - centre).length();
                let v = f.speed()[grid.index(i, j, k)];
                // Anti-aliased over one spacing: u inside R − h/2, 0 beyond R + h/2.
                let face = [i, j, k].iter().any(|&q| q == 0 || q == grid.n - 1);
                let w = (0.5 + (0.45 - d) / grid.h).clamp(0.0, 1.0);
                let expected = if face { 0.0 } else { 3.0 * w };
                assert!(
                    (v - expected).abs() < 1e-5,
                    "node {i},{j},{k} d={d}: {v} vs {expected}"
                );
                if d < 0.45 - 0.5 * grid.h - 1e-4 {
                    assert_eq!(v, 3.0);
                }
                if d > 0.45 + 0.5 * grid.h + 1e-4 {
                    assert_eq!(v, 0.0);
                }
            }
        }
    }
    // With a = 0 the only change is τc per step: the sphere decays linearly at rate c, then
    // is clamped at 0; the faces stay 0.
    for step in 1..=80 {
        f.step();
        let expected = (3.0 - 5.0 * 0.01 * step as f32).max(0.0);
        let got = f.speed()[grid.index(10, 10, 10)];
        assert!(
            (got - expected).abs() < 1e-5,
            "step {step}: {got} vs {expected}"
        );
    }
    assert_eq!(f.max_speed(), 0.0);

    // With diffusion, a uniform interior decays at rate c far from the faces (until the
    // faces' influence arrives), and the faces stay 0.
    let grid = cube(41, 4.0);
    let mut f = Field::new(grid, 0.01, -2.0, 0.01);
    f.set_with(|_| 10.0);
    f.set_with(|p| {
        if [p.x, p.y, p.z]
            .iter()
            .any(|&q| q <= 1e-6 || q >= 4.0 - 1e-6)
        {
            0.0
        } else {
            10.0
        }
    });
    for _ in 0..50 {
        f.step();
    }
    let c = f.speed()[grid.index(20, 20, 20)];
    assert!((c - (10.0 - 2.0 * 0.5)).abs() < 1e-4, "centre {c}");
    let g = grid;
    for a in 0..g.n {
        for b in 0..g.n {
            for idx in [
                g.index(0, a, b),
                g.index(g.n - 1, a, b),
                g.index(a, 0, b),
                g.index(a, b, g.n - 1),
            ] {
                assert_eq!(f.speed()[idx], 0.0);
            }
        }
    }
}

#[test]
fn explicit_and_douglas_agree_for_small_ratios() {
    // Both are consistent with (4): at r = 0.05 they must agree to O(τ) of each other.
    let grid = cube(21, L);
    let tau = 0.05 * grid.h * grid.h / A;
    let mut d = Field::new(grid, A, -1.0, tau);
    d.set_sphere(1.0, 0.3);
    let mut e = d.clone();
    for _ in 0..100 {
        d.douglas();
        e.explicit_sweep();
    }
    let diff = d
        .speed()
        .iter()
        .zip(e.speed())
        .fold(0.0f32, |m, (a, b)| m.max((a - b).abs()));
    assert!(diff < 0.02 * d.max_speed(), "douglas vs explicit {diff}");
}

#[test]
fn gradient_and_trilinear_sampling_are_exact_on_linear_fields() {
    let grid = Grid::centred(Vec3::new(1.0, 2.0, -3.0), 0.75, 7);
    let mut f = Field::new(grid, 0.1, 0.0, 0.01);
    let lin = |p: Vec3| 2.0 + 0.5 * p.x - 1.25 * p.y + 3.0 * p.z;
    f.set_with(lin);
    for (idx, s) in f.sampled().iter().enumerate() {
        let expect = Vec4::new(f.speed()[idx], 0.5, -1.25, 3.0);
        assert!(
            (*s - expect).abs().max_element() < 1e-4,
            "node {idx}: {s} vs {expect}"
        );
    }
    let mut state = 12345u32;
    let mut rnd = || {
        state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (state >> 8) as f32 / (1u32 << 24) as f32
    };
    for _ in 0..1000 {
        let p = grid.origin + Vec3::new(rnd(), rnd(), rnd()) * 1.5;
        let s = f.sample(p);
        assert!((s.x - lin(p)).abs() < 1e-4, "{p}: {} vs {}", s.x, lin(p));
        assert!((s.y - 0.5).abs() < 1e-4 && (s.z + 1.25).abs() < 1e-4 && (s.w - 3.0).abs() < 1e-4);
    }
    // Corners and faces of the grid are inside; anything beyond, and NaN, is zero.
    let top = grid.origin + Vec3::splat(1.5);
    assert!((f.sample(top).x - lin(top)).abs() < 1e-4);
    for p in [
        top + Vec3::new(1e-3, 0.0, 0.0),
        grid.origin - Vec3::new(0.0, 1e-3, 0.0),
        Vec3::splat(f32::NAN),
        Vec3::splat(f32::INFINITY),
    ] {
        assert_eq!(f.sample(p), Vec4::ZERO, "{p}");
    }
}
