//! The commands themselves: each takes the parsed options and prints what it did.

use std::time::Instant;

use blastfield::bake::BakeOptions;
use blastfield::fracture::fracture;
use blastfield::report;
use blastfield::scene::in_metres;
use blastfield::session::{Model, Solver};
use blastfield::sim::{FragmentState, Simulation};

use crate::{cut_params, effective_thickness, load, session, Failure, Options};

pub(crate) fn inspect(o: &Options) -> Result<(), Failure> {
    let t0 = Instant::now();
    let Model { mesh, warnings, .. } = load(&o.model)?;
    let mesh = in_metres(&mesh, o.settings.units);
    let load_ms = t0.elapsed().as_secs_f64() * 1e3;
    let b = mesh
        .bounds()
        .ok_or_else(|| Failure::Input(format!("{}: no vertices", o.model)))?;
    say!("model       {}", o.model);
    say!("triangles   {}", mesh.triangles.len());
    say!("vertices    {}", mesh.positions.len());
    say!(
        "parts       {} (mesh nodes; `--parts` uses them as fragments)",
        mesh.part_count.max(1)
    );
    say!(
        "bounds      min {:.4?}  max {:.4?}  (m)",
        b.min.to_array(),
        b.max.to_array()
    );
    say!("area        {:.5} m²", mesh.area());
    say!("uvs/colours {}/{}", mesh.has_uvs, mesh.has_colors);
    for (i, m) in mesh.materials.iter().enumerate() {
        say!(
            "material {i}  {:<16} base colour {:.3?}{}",
            m.name,
            m.base_color.to_array(),
            if m.base_color_texture.is_some() {
                ", textured"
            } else {
                ""
            }
        );
    }
    for w in &warnings {
        say!("warning     {w}");
    }
    say!("loaded in   {load_ms:.1} ms");
    let t1 = Instant::now();
    let f = fracture(&mesh, &cut_params(o, effective_thickness(o, &mesh)?))
        .map_err(|e| Failure::Input(format!("{}: {e}", o.model)))?;
    say!(
        "fracture    {} pieces requested → {} fragments ({} islands), {} render triangles, {:.1} ms",
        o.pieces,
        f.fragments.len(),
        f.report.islands,
        f.render.triangle_count(),
        t1.elapsed().as_secs_f64() * 1e3
    );
    Ok(())
}

pub(crate) fn cut(o: &Options) -> Result<(), Failure> {
    let mesh = load(&o.model)?.mesh;
    let mesh = in_metres(&mesh, o.settings.units);
    let t0 = Instant::now();
    let f = fracture(&mesh, &cut_params(o, effective_thickness(o, &mesh)?))
        .map_err(|e| Failure::Input(format!("{}: {e}", o.model)))?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let r = &f.report;
    let areas: Vec<f32> = f.fragments.iter().map(|g| g.area).collect();
    let (lo, hi) = areas
        .iter()
        .fold((f32::INFINITY, 0.0f32), |(l, h), &a| (l.min(a), h.max(a)));
    let mean = areas.iter().sum::<f32>() / areas.len().max(1) as f32;
    say!(
        "fragments       {} (requested {}, non-empty cells {}, islands {}, merged {})",
        r.produced,
        r.requested,
        r.cells_nonempty,
        r.islands,
        r.islands_merged
    );
    say!(
        "triangles       {} in, {} split along cracks, {} degenerate dropped",
        r.triangles_in,
        r.triangles_split,
        r.degenerate_dropped
    );
    say!(
        "render mesh     {} vertices, {} triangles",
        f.render.vertex_count(),
        f.render.triangle_count()
    );
    say!(
        "area            mesh {:.6} m², fragments {:.6} m²",
        r.mesh_area,
        r.fragment_area
    );
    say!(
        "fragment area   min {lo:.3e}  mean {mean:.3e}  max {hi:.3e} m²  (max/min {:.1})",
        hi / lo.max(f32::MIN_POSITIVE)
    );
    say!("time            {ms:.1} ms");
    Ok(())
}

pub(crate) fn simulate(o: &Options) -> Result<(), Failure> {
    let mut session = session(o, load(&o.model)?)?;
    let scene = session.scene_mut();
    if let Some((times, scaled)) = &o.report {
        let k = if *scaled {
            scene.scale.time_scale()
        } else {
            1.0
        };
        let times: Vec<f32> = times.iter().map(|t| t * k).collect();
        let r = report::run(scene, &o.model, &times);
        let json = serde_json::to_string(&r).map_err(|e| Failure::Input(e.to_string()))?;
        say!("{json}");
        return Ok(());
    }
    let steps = (o.seconds.unwrap_or(2.0) / scene.sim.params().tau).round() as u32;
    let t0 = Instant::now();
    let solver = run_steps(&mut scene.sim, steps, o.solver)?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let f = scene.sim.fragments();
    if o.positions {
        let positions: Vec<[f32; 3]> = f.position.iter().map(|p| p.to_array()).collect();
        let json = serde_json::json!({ "time": scene.sim.time(), "positions": positions });
        say!("{json}");
        return Ok(());
    }
    let speed_max = f.velocity.iter().map(|v| v.length()).fold(0.0f32, f32::max);
    let spread = (0..f.len())
        .map(|i| (f.position[i] - f.rest_centre[i]).length())
        .fold(0.0f32, f32::max);
    say!(
        "blast point     {:.4?}",
        scene.sim.blast(0).point.to_array()
    );
    say!(
        "fragments       {} ({} moving, {} resting, {} still)",
        f.len(),
        f.count(FragmentState::Moving),
        f.count(FragmentState::Resting),
        f.count(FragmentState::Still)
    );
    say!(
        "simulated       {:.2} s in {steps} steps, {ms:.1} ms ({:.3} ms/step)",
        scene.sim.time(),
        ms / f64::from(steps.max(1))
    );
    say!("largest speed   {speed_max:.2} m/s, farthest flight {spread:.2} m");
    say!("solver          {solver}");
    say!("state hash      {:#018x}", scene.sim.state_hash());
    Ok(())
}

/// Takes `steps` steps of `sim` with `solver`; returns the solver in words.
fn run_steps(sim: &mut Simulation, steps: u32, solver: Solver) -> Result<String, Failure> {
    if solver == Solver::Cpu {
        for _ in 0..steps {
            sim.step();
        }
        return Ok("cpu".into());
    }
    gpu_steps(sim, steps)
}

/// [`run_steps`] in compute shaders: the simulation uploaded, stepped, and read back.
#[cfg(all(feature = "gpu", not(target_arch = "wasm32")))]
fn gpu_steps(sim: &mut Simulation, steps: u32) -> Result<String, Failure> {
    use blastfield::compute::{native_device, GpuSimulation};
    let (device, queue, adapter) =
        native_device(wgpu::Limits::default()).map_err(Failure::Input)?;
    let mut gpu = GpuSimulation::new(&device, sim).map_err(Failure::Input)?;
    // A few hundred steps a submission: one long command buffer would hold the GPU for
    // seconds (a desktop's driver may reset it).
    let mut left = steps;
    while left > 0 {
        let n = left.min(256);
        gpu.step(&device, &queue, n);
        device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Failure::Input(format!("the GPU failed: {e}")))?;
        left -= n;
    }
    let state = pollster::block_on(gpu.read_checkpoint(&device, &queue)).map_err(Failure::Input)?;
    sim.restore(&state).map_err(Failure::Input)?;
    Ok(format!("gpu: {adapter}"))
}

#[cfg(not(all(feature = "gpu", not(target_arch = "wasm32"))))]
fn gpu_steps(_: &mut Simulation, _: u32) -> Result<String, Failure> {
    Err(Failure::Input(
        "this build has no GPU (feature `gpu`)".into(),
    ))
}

pub(crate) fn bake(o: &Options) -> Result<(), Failure> {
    let model = load(&o.model)?;
    let opts = BakeOptions {
        seconds: o.seconds.unwrap_or(BakeOptions::default().seconds),
        fps: o.fps,
        every_step: o.every_step,
        uncompressed: o.uncompressed,
    };
    let t0 = Instant::now();
    let mut session = session(o, model)?;
    let cut_ms = t0.elapsed().as_secs_f64() * 1e3;
    let t1 = Instant::now();
    let (bytes, stats) = session
        .bake(&opts)
        .map_err(|e| Failure::Input(e.to_string()))?;
    let bake_ms = t1.elapsed().as_secs_f64() * 1e3;
    std::fs::write(&o.out, &bytes).map_err(|e| Failure::Input(format!("{}: {e}", o.out)))?;
    say!("wrote           {} ({} bytes)", o.out, bytes.len());
    say!(
        "nodes           {} fragments, {} vertices, {} triangles",
        stats.nodes,
        stats.vertices,
        stats.triangles
    );
    say!(
        "keys            {} in {} channels ({} samples per channel before collapsing)",
        stats.keys,
        stats.channels,
        stats.samples
    );
    say!(
        "time            cut {cut_ms:.1} ms, bake {bake_ms:.1} ms ({} steps, {:.2} s simulated)",
        stats.steps,
        stats.steps as f32 * session.scene().sim.params().tau
    );
    Ok(())
}

#[cfg(all(feature = "gpu", not(target_arch = "wasm32")))]
pub(crate) fn figure(o: &Options) -> Result<(), Failure> {
    let mut session = session(o, load(&o.model)?)?;
    let scene = session.scene_mut();
    let k = scene.scale.time_scale();
    let times = o
        .times
        .clone()
        .unwrap_or_else(|| [0.14, 0.28, 0.45].iter().map(|t| t * k).collect());
    let (w, h) = o.size;
    let pic = pollster::block_on(blastfield::render::figure::figure(
        scene,
        &times,
        (w, h),
        if o.side {
            blastfield::render::figure::FigureView::Side
        } else {
            blastfield::render::figure::FigureView::Start
        },
    ))
    .map_err(Failure::Input)?;
    let out = if o.out == "blast.glb" {
        "figure.png"
    } else {
        &o.out
    };
    pic.write_png(out)
        .map_err(|e| Failure::Input(format!("{out}: {e}")))?;
    say!(
        "wrote           {out} ({}×{}, t = {})",
        pic.width,
        pic.height,
        times
            .iter()
            .map(|t| format!("{t:.3} s"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

#[cfg(not(all(feature = "gpu", not(target_arch = "wasm32"))))]
pub(crate) fn figure(_: &Options) -> Result<(), Failure> {
    Err(Failure::Input(
        "figure draws with the GPU: this build was made without the `gpu` feature".into(),
    ))
}
