//! Offscreen rendering on a real wgpu device (lavapipe / llvmpipe natively): the teapot is
//! drawn where it should be, in its colour, and a detonation changes the picture where the
//! fragments move.

#[path = "common/gpu.rs"]
mod gpu;

use blastfield::fracture::FractureParams;
use blastfield::gpu::device::{self, Wanted};
use blastfield::model::teapot::teapot_default;
use blastfield::render::{Offscreen, OrbitCamera, Renderer, View, OFFSCREEN_FORMAT};
use blastfield::scene::{Scene, Settings};
use blastfield::sim::smoke::Smoke;

const W: u32 = 192;
const H: u32 = 144;

fn device() -> Option<(wgpu::Device, wgpu::Queue, String)> {
    if gpu::skipped(std::thread::current().name().unwrap_or("a render test")) {
        return None;
    }
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor {
        backends: wgpu::Backends::VULKAN | wgpu::Backends::GL,
        ..wgpu::InstanceDescriptor::new_without_display_handle()
    });
    // The browser's WebGL2 path is the weakest target: hold the native device to its limits.
    let wanted = Wanted {
        power: wgpu::PowerPreference::default(),
        limits: Some(wgpu::Limits::downlevel_webgl2_defaults()),
        label: "blastfield test device",
        ..Wanted::default()
    };
    let o = pollster::block_on(device::open(&instance, wanted)).unwrap_or_else(|e| {
        panic!("{e} (install mesa-vulkan-drivers for lavapipe; `make test` does)")
    });
    let name = format!("{} ({:?})", o.info.name, o.info.backend);
    Some((o.device, o.queue, name))
}

fn render(
    renderer: &mut Renderer,
    scene: &Scene,
    view: &View,
    target: &Offscreen,
    device: &wgpu::Device,
    queue: &wgpu::Queue,
) -> Vec<u8> {
    renderer.update(&scene.sim, view.show_slice);
    renderer.render(&target.view, target.width, target.height, &scene.sim, view);
    pollster::block_on(target.read_rgba(device, queue)).expect("read back")
}

fn differs(a: &[u8], b: &[u8], i: usize) -> bool {
    (0..3).any(|c| (i32::from(a[i * 4 + c]) - i32::from(b[i * 4 + c])).abs() > 12)
}

/// A device, the teapot scene, a renderer with it and one without, a target and the view.
struct Rig {
    device: wgpu::Device,
    queue: wgpu::Queue,
    scene: Scene,
    renderer: Renderer,
    empty: Renderer,
    target: Offscreen,
    view: View,
}

impl Rig {
    /// `None` when the GPU tests are skipped.
    fn new() -> Option<Self> {
        let (device, queue, name) = device()?;
        println!("adapter: {name}");
        let scene = Scene::new(
            &teapot_default(),
            &FractureParams::default(),
            &Settings::default(),
            &[],
        )
        .unwrap();
        let mut renderer = Renderer::new(&device, &queue, OFFSCREEN_FORMAT, 1);
        renderer.set_model(&scene.fractured, &[]);
        let empty = Renderer::new(&device, &queue, OFFSCREEN_FORMAT, 1);
        let target = Offscreen::new(&device, W, H);
        let view = View {
            camera: OrbitCamera::framing(scene.bounds.center(), scene.bounds.radius()),
            show_ground: false,
            // The fragments alone unless a test asks for the flash and fireball.
            show_flash: false,
            ..View::default()
        };
        Some(Self {
            device,
            queue,
            scene,
            renderer,
            empty,
            target,
            view,
        })
    }

    /// The scene drawn with the model (`model`) or with the empty renderer, as `view` shows it.
    fn draw(&mut self, model: bool, view: &View) -> Vec<u8> {
        let r = if model {
            &mut self.renderer
        } else {
            &mut self.empty
        };
        render(
            r,
            &self.scene,
            view,
            &self.target,
            &self.device,
            &self.queue,
        )
    }

    /// Pixels the model covers: those that differ from the bare background.
    fn covered(&mut self) -> (Vec<u8>, Vec<usize>) {
        let view = self.view;
        let background = self.draw(false, &view);
        let before = self.draw(true, &view);
        let covered = (0..(W * H) as usize)
            .filter(|&i| differs(&before, &background, i))
            .collect();
        (before, covered)
    }

    fn run(&mut self, steps: u32) {
        self.scene.sim.reset();
        for _ in 0..steps {
            self.scene.sim.step();
        }
    }
}

#[test]
fn the_teapot_is_drawn_in_the_middle_in_its_colour() {
    let Some(mut rig) = Rig::new() else {
        return;
    };
    let view = rig.view;
    let (before, covered) = rig.covered();
    let again = rig.draw(true, &view);
    assert_eq!(before, again, "the same scene renders the same pixels");
    std::fs::create_dir_all("target/artifacts").unwrap();
    write_ppm("target/artifacts/render_before.ppm", &before);

    let n = (W * H) as usize;
    let coverage = covered.len() as f32 / n as f32;
    println!("teapot coverage {:.1}% of the frame", coverage * 100.0);
    // Framed so that the bounding sphere spans the view height, the teapot fills a good part
    // of the frame but not all of it; these bounds catch an empty frame, a frame filled by a
    // broken projection, or a model drawn far off-centre.
    assert!((0.08..0.6).contains(&coverage), "coverage {coverage}");
    let centre = ((H / 2) * W + W / 2) as usize;
    assert!(
        covered.contains(&centre),
        "the model is not at the centre of the frame"
    );
    // The teapot's colour: a lit, warm, light ceramic — its mean is brighter than the
    // background and not saturated to white.
    let mean: [f32; 3] = std::array::from_fn(|ch| {
        covered
            .iter()
            .map(|&i| f32::from(before[i * 4 + ch]))
            .sum::<f32>()
            / covered.len() as f32
    });
    println!("mean model colour {mean:?}");
    assert!(mean.iter().all(|&m| m > 60.0 && m < 250.0), "{mean:?}");
}

#[test]
fn a_detonation_changes_the_picture_where_the_model_was() {
    let Some(mut rig) = Rig::new() else {
        return;
    };
    let view = rig.view;
    let (before, covered) = rig.covered();
    // After 0.3 s the fragments have moved, so the picture changes, mostly where the model
    // was (and around it, where pieces fly).
    rig.run(30);
    let after = rig.draw(true, &view);
    let n = (W * H) as usize;
    let changed = (0..n).filter(|&i| differs(&before, &after, i)).count();
    let changed_on_model = covered
        .iter()
        .filter(|&&i| differs(&before, &after, i))
        .count();
    println!("changed {changed} px, {changed_on_model} on the model");
    assert!(
        changed as f32 > 0.02 * n as f32,
        "the blast changed too little: {changed}"
    );
    assert!(changed_on_model as f32 > 0.05 * covered.len() as f32);
    std::fs::create_dir_all("target/artifacts").unwrap();
    write_ppm("target/artifacts/render_after.ppm", &after);
}

#[test]
fn every_overlay_draws_something_of_its_own() {
    let Some(mut rig) = Rig::new() else {
        return;
    };
    let view = rig.view;
    let n = (W * H) as usize;
    // 0.08 s into a fresh blast: pieces in flight, the front near the model, the field strong.
    rig.run(8);
    let base = rig.draw(true, &view);
    for (name, v) in [
        (
            "velocity lines",
            View {
                show_arrows: true,
                ..view
            },
        ),
        (
            "wave front",
            View {
                show_front: true,
                ..view
            },
        ),
        (
            "fireball",
            View {
                show_flash: true,
                ..view
            },
        ),
    ] {
        let img = rig.draw(true, &v);
        let added = (0..n).filter(|&i| differs(&base, &img, i)).count();
        println!("{name}: {added} px");
        assert!(added > 20, "{name} drew nothing visible ({added} px)");
    }
    // The slice lies inside the teapot (hidden by its walls): check it without the model, two
    // steps in, while the field is strong.
    rig.run(2);
    println!("field max {:.2} m/s", rig.scene.sim.field(0).max_speed());
    let bare = rig.draw(false, &view);
    let slice = rig.draw(
        false,
        &View {
            show_slice: true,
            ..view
        },
    );
    let added = (0..n).filter(|&i| differs(&bare, &slice, i)).count();
    println!("field slice: {added} px");
    assert!(
        added as f32 > 0.01 * n as f32,
        "field slice drew too little ({added} px)"
    );
    let with = rig.draw(
        true,
        &View {
            show_front: true,
            show_slice: true,
            show_arrows: true,
            show_ground: true,
            ..view
        },
    );
    std::fs::create_dir_all("target/artifacts").unwrap();
    write_ppm("target/artifacts/render_overlays.ppm", &with);
}

/// Mean luminance (0–255) of the pixels of `img` within `radius` pixels of the middle.
fn luminance_near_middle(img: &[u8], radius: f32) -> f32 {
    let (mut sum, mut n) = (0.0f32, 0u32);
    for y in 0..H {
        for x in 0..W {
            let (dx, dy) = (x as f32 - W as f32 / 2.0, y as f32 - H as f32 / 2.0);
            if dx * dx + dy * dy <= radius * radius {
                let i = ((y * W + x) * 4) as usize;
                sum += 0.2126 * f32::from(img[i])
                    + 0.7152 * f32::from(img[i + 1])
                    + 0.0722 * f32::from(img[i + 2]);
                n += 1;
            }
        }
    }
    sum / n as f32
}

#[test]
fn the_flash_lights_the_model_for_a_moment_and_then_nothing_of_it_is_drawn() {
    let Some(mut rig) = Rig::new() else {
        return;
    };
    let off = View {
        show_ground: true,
        ..rig.view
    };
    let on = View {
        show_flash: true,
        ..off
    };
    // 0.02 s after the detonation: the flash at e^(−0.02/0.056) of its peak.
    rig.run(2);
    let (dark, lit) = (rig.draw(true, &off), rig.draw(true, &on));
    let (a, b) = (
        luminance_near_middle(&dark, 40.0),
        luminance_near_middle(&lit, 40.0),
    );
    println!("luminance round the blast point at 0.02 s: {a:.1} without the flash, {b:.1} with");
    assert!(
        b > 1.2 * a,
        "the flash raised the luminance from {a:.1} to {b:.1} only"
    );
    // Two seconds on the flash and the fireball are gone: with them on, the same pixels.
    rig.run(200);
    assert!(
        rig.draw(true, &off) == rig.draw(true, &on),
        "something of the flash is drawn at 2 s"
    );
    std::fs::create_dir_all("target/artifacts").unwrap();
    write_ppm("target/artifacts/render_flash.ppm", &lit);
}

#[test]
fn smoke_and_dust_draw_as_billboards_once_uploaded() {
    let Some(mut rig) = Rig::new() else {
        return;
    };
    let (off, on) = (
        View {
            show_smoke: false,
            ..rig.view
        },
        View {
            show_smoke: true,
            ..rig.view
        },
    );
    // Nothing uploaded: nothing drawn.
    rig.run(60);
    assert!(
        rig.draw(true, &off) == rig.draw(true, &on),
        "smoke drawn before any was uploaded"
    );
    // 0.6 s of smoke stepped beside the blast.
    rig.scene.sim.reset();
    let mut smoke = Smoke::new(&rig.scene.sim);
    for _ in 0..60 {
        rig.scene.sim.step();
        smoke.step(&rig.scene.sim);
    }
    rig.renderer.update_particles(&{
        let mut rows = Vec::new();
        smoke.rows(&mut rows);
        rows
    });
    let (without, with) = (rig.draw(true, &off), rig.draw(true, &on));
    let n = (W * H) as usize;
    let added = (0..n).filter(|&i| differs(&without, &with, i)).count();
    println!("{} particles: {added} px", smoke.particles.len());
    assert!(
        added as f32 > 0.02 * n as f32,
        "the smoke changed {added} px only"
    );
    std::fs::create_dir_all("target/artifacts").unwrap();
    write_ppm("target/artifacts/render_smoke.ppm", &with);
}

/// A change to the scene, the view or the canvas size.
type Change = dyn Fn(&mut Rig, &mut View, &mut (u32, u32));

/// The web view draws a frame only when `prepare` finds its picture would change: every change
/// to what is shown is drawn (once), and what the canvas holds always equals a full draw of
/// the same state.
#[test]
fn a_frame_is_skipped_only_when_its_picture_would_not_change() {
    let Some(mut rig) = Rig::new() else {
        return;
    };
    let mut reference = Renderer::new(&rig.device, &rig.queue, OFFSCREEN_FORMAT, 1);
    reference.set_model(&rig.scene.fractured, &[]);
    // The canvas at each size it takes, and a target for the full draw beside it.
    let canvases = [(W, H), (W / 2, H)].map(|(w, h)| {
        (
            (w, h),
            Offscreen::new(&rig.device, w, h),
            Offscreen::new(&rig.device, w, h),
        )
    });
    let mut view = rig.view;
    let mut size = (W, H);
    // One animation frame: prepare, and draw only when it says so; then the canvas must hold
    // exactly what a full draw of the same state gives.
    let mut frame = |rig: &mut Rig, view: &View, size: (u32, u32)| -> bool {
        let (_, canvas, spare) = canvases.iter().find(|c| c.0 == size).unwrap();
        let new = rig.renderer.prepare(&rig.scene.sim, view, size);
        if new {
            rig.renderer
                .render(&canvas.view, size.0, size.1, &rig.scene.sim, view);
        }
        let shown = pollster::block_on(canvas.read_rgba(&rig.device, &rig.queue)).unwrap();
        reference.update(&rig.scene.sim, view.show_slice);
        reference.render(&spare.view, size.0, size.1, &rig.scene.sim, view);
        let full = pollster::block_on(spare.read_rgba(&rig.device, &rig.queue)).unwrap();
        assert!(shown == full, "the canvas does not show the current state");
        new
    };
    assert!(frame(&mut rig, &view, size), "the first frame is drawn");
    assert!(
        !frame(&mut rig, &view, size),
        "an untouched view draws nothing"
    );
    let changes: [(&str, &Change); 8] = [
        ("orbit", &|_, v, _| v.camera.orbit(30.0, 5.0, 0.01)),
        ("zoom", &|_, v, _| v.camera.zoom(0.8)),
        ("a step of the blast", &|r, _, _| r.scene.sim.step()),
        ("the wave front shown", &|_, v, _| v.show_front = true),
        ("the field slice shown", &|_, v, _| v.show_slice = true),
        ("the background", &|_, v, _| v.background.x += 0.2),
        ("another size", &|_, _, s| *s = (W / 2, H)),
        ("back to the first size", &|_, _, s| *s = (W, H)),
    ];
    for (what, change) in changes {
        change(&mut rig, &mut view, &mut size);
        assert!(frame(&mut rig, &view, size), "{what}: not drawn");
        assert!(!frame(&mut rig, &view, size), "{what}: drawn twice");
    }
    // A blast in flight draws every frame.
    for _ in 0..3 {
        rig.scene.sim.step();
        assert!(
            frame(&mut rig, &view, size),
            "a moving blast skipped a frame"
        );
    }
    // A new model (or texture) is drawn even when nothing else changed; so is a reset.
    rig.renderer.set_model(&rig.scene.fractured, &[]);
    assert!(frame(&mut rig, &view, size), "a new model: not drawn");
    rig.scene.sim.reset();
    assert!(frame(&mut rig, &view, size), "a reset: not drawn");
    assert!(!frame(&mut rig, &view, size));
}

/// A viewable artefact without an image dependency.
fn write_ppm(path: &str, rgba: &[u8]) {
    let mut out = format!("P6\n{W} {H}\n255\n").into_bytes();
    for px in rgba.chunks_exact(4) {
        out.extend_from_slice(&px[..3]);
    }
    std::fs::write(path, out).unwrap();
}

/// Each material draws its own base-colour image: the teapot's triangles left of its axis
/// use a red image, those right of it a blue one (layers of one array texture), and a
/// material whose layer has no image yet keeps its base colour.
#[test]
fn every_material_draws_its_own_texture() {
    use blastfield::model::Material;
    let Some((device, queue, _)) = device() else {
        return;
    };
    let mut mesh = teapot_default();
    let white = |name: &str| Material {
        name: name.to_owned(),
        base_color: glam::Vec4::ONE,
        base_color_texture: None,
        double_sided: true,
    };
    mesh.materials = vec![white("left"), white("right")];
    mesh.triangle_material = mesh
        .triangles
        .iter()
        .map(|t| u32::from(t.iter().map(|&i| mesh.positions[i as usize].x).sum::<f32>() > 0.0))
        .collect();
    let scene = Scene::new(&mesh, &FractureParams::default(), &Settings::default(), &[]).unwrap();
    let view = View {
        camera: OrbitCamera::framing(scene.bounds.center(), scene.bounds.radius()),
        show_ground: false,
        crack_width: 0.0,
        ..View::default()
    };
    let target = Offscreen::new(&device, W, H);
    let mut renderer = Renderer::new(&device, &queue, OFFSCREEN_FORMAT, 1);
    let layers = [Some(0), Some(1)];
    let solid = |rgb: [u8; 3]| [rgb[0], rgb[1], rgb[2], 255].repeat(4 * 4);
    // Red-, blue- and grey-dominated pixels of a frame.
    let hues = |renderer: &mut Renderer| {
        let px = render(renderer, &scene, &view, &target, &device, &queue);
        let mut counts = [0usize; 3];
        for p in px.chunks_exact(4) {
            let (r, b) = (i32::from(p[0]), i32::from(p[2]));
            if r > b + 40 {
                counts[0] += 1;
            } else if b > r + 40 {
                counts[1] += 1;
            } else {
                counts[2] += 1;
            }
        }
        (counts, px)
    };

    renderer.set_model(&scene.fractured, &layers);
    let (plain, _) = hues(&mut renderer);
    assert!(
        !renderer.set_texture_layer((2, 2), (4, 4), &solid([255, 0, 0])),
        "a layer beyond the count"
    );
    assert!(
        !renderer.set_texture_layer((2, 0), (4, 4), &[0; 12]),
        "data of the wrong length"
    );
    assert!(renderer.set_texture_layer((2, 0), (4, 4), &solid([230, 20, 20])));
    renderer.set_model(&scene.fractured, &layers);
    let (half, _) = hues(&mut renderer);
    assert!(renderer.set_texture_layer((2, 1), (4, 4), &solid([20, 20, 230])));
    renderer.set_model(&scene.fractured, &layers);
    let (both, picture) = hues(&mut renderer);
    std::fs::create_dir_all("target/artifacts").unwrap();
    write_ppm("target/artifacts/render_textures.ppm", &picture);
    println!("red/blue/other pixels: plain {plain:?}, red only {half:?}, both {both:?}");
    assert_eq!(
        [plain[0], plain[1]],
        [0, 0],
        "no image yet: the base colour"
    );
    assert!(half[0] > 500 && half[1] == 0, "{half:?}");
    assert!(both[0] > 500 && both[1] > 500, "{both:?}");
    // A new model drops the images: the base colour again.
    renderer.clear_base_texture();
    renderer.set_model(&scene.fractured, &layers);
    let (cleared, _) = hues(&mut renderer);
    assert_eq!([cleared[0], cleared[1]], [0, 0], "{cleared:?}");
}

/// The browser spreads a large model's upload over frames (`begin_model`, then
/// `continue_model` a slice at a time): the model is drawn only when complete, and then exactly
/// as one written whole.
#[test]
fn a_model_uploaded_a_slice_at_a_time_draws_as_one_written_whole() {
    let Some((device, queue, _)) = device() else {
        return;
    };
    let mesh = blastfield::model::teapot::teapot(40);
    let scene = Scene::new(&mesh, &FractureParams::default(), &Settings::default(), &[]).unwrap();
    let vertices = scene.fractured.render.positions.len();
    assert!(
        vertices > 1 << 16,
        "{vertices} vertices: too few for several slices"
    );
    let target = Offscreen::new(&device, W, H);
    let view = View {
        camera: OrbitCamera::framing(scene.bounds.center(), scene.bounds.radius()),
        show_ground: false,
        ..View::default()
    };
    let mut whole = Renderer::new(&device, &queue, OFFSCREEN_FORMAT, 1);
    whole.set_model(&scene.fractured, &[]);
    let expected = render(&mut whole, &scene, &view, &target, &device, &queue);

    let mut sliced = Renderer::new(&device, &queue, OFFSCREEN_FORMAT, 1);
    let empty = render(&mut sliced, &scene, &view, &target, &device, &queue);
    sliced.begin_model(&scene.fractured, &[]);
    let mut calls = 0;
    while !sliced.continue_model(&scene.fractured, &mut || false) {
        calls += 1;
        assert!(sliced.uploading());
        let partial = render(&mut sliced, &scene, &view, &target, &device, &queue);
        assert_eq!(partial, empty, "a part of the model was drawn");
    }
    assert!(!sliced.uploading());
    assert!(calls >= 2, "{calls} calls before the last");
    let drawn = render(&mut sliced, &scene, &view, &target, &device, &queue);
    assert_ne!(drawn, empty);
    assert_eq!(drawn, expected);
}
