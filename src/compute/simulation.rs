//! [`GpuSimulation`]: a whole [`Simulation`] step on the GPU — the wake-up, every blast's
//! Douglas step and gradient ([`GpuField`]), and the fragments' motion — with the fragments'
//! transforms written into a buffer laid out as the renderer's transform texture, so that
//! nothing has to come back to the CPU per frame.

use glam::{Quat, Vec3};
use wgpu::util::DeviceExt;

use super::field::GpuField;
use super::{buffer_entry, compute_pipelines, Shader};
use crate::gpu::readback::{map_read, read_buffer};
use crate::gpu::FragmentRaw;
use crate::sim::{
    step_end,
    support::{HULL_EPS, MAX_HULL_EDGES, STAND_ANGLE, SUPPORT_TOL},
    Checkpoint, Contact, FragmentState, Front, Simulation, DRAG_STEP, MAX_SPEED, MAX_SUBSTEPS,
};

/// Most blasts one GPU simulation takes (`MAX_BLASTS` in `fragments.wgsl`).
pub const MAX_GPU_BLASTS: usize = 8;
/// Invocations per workgroup of the fragment passes.
const GROUP: u32 = 64;
/// Bytes between two steps' blocks in the step uniform (the dynamic-offset alignment every
/// device accepts).
const STEP_STRIDE: u64 = 256;
/// Storage buffers the fragment passes bind.
const STORAGE_BINDINGS: u32 = 6;

/// `Grid` in `fragments.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct GridRaw {
    origin: [f32; 3],
    inv_h: f32,
    n: u32,
    offset: u32,
    _pad: [u32; 2],
}

/// `Law` in `fragments.wgsl`: the motion law, the ground and the blasts' grids.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct LawRaw {
    gravity: [f32; 3],
    alpha: f32,
    drag_k: f32,
    push_sum: u32,
    ground: u32,
    ground_y: f32,
    restitution: f32,
    friction: f32,
    spin_damping: f32,
    rest_speed: f32,
    rest_accel: f32,
    inv_tau: f32,
    count: u32,
    blasts: u32,
    max_speed: f32,
    drag_step: f32,
    max_substeps: f32,
    support_tol: f32,
    stand_angle: f32,
    down: f32,
    launch_after: f32,
    max_hull_edges: u32,
    hull_eps: f32,
    _pad: [u32; 3],
    grids: [GridRaw; MAX_GPU_BLASTS],
}

/// `Step` in `fragments.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct StepRaw {
    start: f32,
    end: f32,
    live: u32,
    _pad: u32,
    radius: [f32; MAX_GPU_BLASTS],
}

/// `Frag` in `fragments.wgsl`: what a step changes.
#[repr(C)]
#[derive(Clone, Copy, Default, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct FragRaw {
    position: [f32; 3],
    wake_time: f32,
    velocity: [f32; 3],
    state: u32,
    rotation: [f32; 4],
    omega: [f32; 3],
    has_push: u32,
    push: [f32; 3],
    _pad: f32,
    launch: [f32; 3],
    has_launch: u32,
    peak_y: f32,
    turned: f32,
    reach: f32,
    grounded: u32,
}

/// `Body` in `fragments.wgsl`: what a step reads and never changes.
#[repr(C)]
#[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct BodyRaw {
    rest_centre: [f32; 3],
    load: f32,
    bound: f32,
    first: u32,
    end: u32,
    _pad: u32,
}

/// `Wake` in `fragments.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
struct WakeRaw {
    omega: [f32; 3],
    distance: f32,
    time: f32,
    _pad: [f32; 3],
}

/// A blast's front and delay: what the CPU needs to write each step's radii.
#[derive(Clone, Copy)]
struct Blast {
    front: Front,
    delay: f32,
}

/// A [`Simulation`] stepping on the GPU. [`GpuSimulation::new`] takes the CPU simulation's
/// state as it is (mid-run included); each step then runs as [`Simulation::step`] would:
/// `wake` → every blast's Douglas step and gradient → `move_fragments`.
pub struct GpuSimulation {
    fields: Vec<GpuField>,
    /// Every blast's `(v, ∇v)` one after another, when there are several (one blast's field
    /// is bound as it is).
    combined: Option<wgpu::Buffer>,
    blasts: Vec<Blast>,
    tau: f32,
    steps: u64,
    time: f32,
    count: u32,
    frags: wgpu::Buffer,
    transforms: wgpu::Buffer,
    schedule: wgpu::Buffer,
    schedule_steps: u32,
    resources: Resources,
    bind_group: wgpu::BindGroup,
    wake: wgpu::ComputePipeline,
    moving: wgpu::ComputePipeline,
}

/// The buffers the bind group is rebuilt from when the schedule grows.
struct Resources {
    layout: wgpu::BindGroupLayout,
    law: wgpu::Buffer,
    bodies: wgpu::Buffer,
    wakes: wgpu::Buffer,
    points: wgpu::Buffer,
}

impl GpuSimulation {
    /// Uploads `sim`'s fields, fragments and the wake-up table (every fragment's distance,
    /// crossing time and spin for every blast, as the CPU computes them).
    ///
    /// # Errors
    /// More than [`MAX_GPU_BLASTS`] blasts, a grid too large for the device
    /// ([`GpuField::new`]), or a device with fewer than six storage buffers per stage (the
    /// WebGPU default is eight).
    pub fn new(device: &wgpu::Device, sim: &Simulation) -> Result<Self, String> {
        fits(device, sim)?;
        let blast_count = sim.blast_count();
        let fields = (0..blast_count)
            .map(|b| GpuField::new(device, sim.field(b)))
            .collect::<Result<Vec<_>, _>>()?;
        let nodes: usize = (0..blast_count).map(|b| sim.field(b).grid().len()).sum();
        let combined = (blast_count > 1).then(|| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("blastfield fields (v, grad v)"),
                size: (nodes * 16) as u64,
                usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        let count = sim.fragments().len() as u32;
        let storage = |label: &str, bytes: &[u8], usage: wgpu::BufferUsages| {
            // A binding may not be empty: a simulation without fragments gets one zero block.
            let zero = [0u8; 128];
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: if bytes.is_empty() { &zero } else { bytes },
                usage: wgpu::BufferUsages::STORAGE | usage,
            })
        };
        let copy = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let frags = storage(
            "blastfield fragments",
            bytemuck::cast_slice(&frag_states(sim)),
            copy,
        );
        let resources = Resources {
            layout: layout(device),
            law: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("blastfield motion law"),
                contents: bytemuck::bytes_of(&law(sim)),
                usage: wgpu::BufferUsages::UNIFORM,
            }),
            bodies: storage(
                "blastfield fragment bodies",
                bytemuck::cast_slice(&bodies(sim)),
                wgpu::BufferUsages::empty(),
            ),
            wakes: storage(
                "blastfield wake-up table",
                bytemuck::cast_slice(&wakes(sim)),
                wgpu::BufferUsages::empty(),
            ),
            points: storage(
                "blastfield fragment vertices",
                bytemuck::cast_slice(&points(sim)),
                wgpu::BufferUsages::empty(),
            ),
        };
        // The transforms of the state as uploaded, so that a copy drawn before its first step
        // (a new device, a paused blast) shows where the pieces are.
        let transforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("blastfield fragment transforms"),
            contents: bytemuck::cast_slice(&initial_transforms(sim)),
            usage: wgpu::BufferUsages::STORAGE | copy,
        });
        let (schedule, schedule_steps) = (schedule_buffer(device, 1), 1);
        let fields_buffer = combined
            .as_ref()
            .unwrap_or_else(|| fields[0].sampled_buffer());
        let bind_group = resources.bind(device, &schedule, &frags, fields_buffer, &transforms);
        let (wake, moving) = pipelines(device, &resources.layout);
        let blasts = (0..blast_count)
            .map(|b| Blast {
                front: sim.front(b),
                delay: sim.blast(b).delay,
            })
            .collect();
        Ok(Self {
            fields,
            combined,
            blasts,
            tau: sim.params().tau,
            steps: sim.steps(),
            time: sim.time(),
            count,
            frags,
            transforms,
            schedule,
            schedule_steps,
            resources,
            bind_group,
            wake,
            moving,
        })
    }

    /// Steps taken (those of the simulation it was made from included).
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time (s) after the steps recorded so far.
    pub fn time(&self) -> f32 {
        self.time
    }

    /// Number of fragments.
    pub fn len(&self) -> usize {
        self.count as usize
    }

    /// True without fragments.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// The field of blast `b`.
    ///
    /// # Panics
    /// If `b` is out of range.
    pub fn field(&self, b: usize) -> &GpuField {
        &self.fields[b]
    }

    /// The fragments' transforms after the last step: a [`FragmentRaw`] per fragment, in rows
    /// of [`crate::gpu::transforms::TRANSFORMS_PER_ROW`] (the tail of the last row zero), as
    /// `COPY_SRC`: a `copy_buffer_to_texture` into the renderer's transform texture.
    pub fn transforms(&self) -> &wgpu::Buffer {
        &self.transforms
    }

    /// Records `count` whole steps into `encoder`. Each step's times and front radii go
    /// through `queue.write_buffer`, so `encoder` must be submitted before the next call.
    pub fn encode_steps(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        count: u32,
    ) {
        if count == 0 {
            return;
        }
        if count > self.schedule_steps {
            self.schedule_steps = count.next_power_of_two();
            self.schedule = schedule_buffer(device, self.schedule_steps);
            let fields = self
                .combined
                .as_ref()
                .unwrap_or_else(|| self.fields[0].sampled_buffer());
            self.bind_group = self.resources.bind(
                device,
                &self.schedule,
                &self.frags,
                fields,
                &self.transforms,
            );
        }
        let mut blocks = vec![0u8; count as usize * STEP_STRIDE as usize];
        let groups = self.count.div_ceil(GROUP).max(1);
        for s in 0..count {
            let block = self.next_step();
            let at = s as usize * STEP_STRIDE as usize;
            blocks[at..at + std::mem::size_of::<StepRaw>()]
                .copy_from_slice(bytemuck::bytes_of(&block));
            let offset = [s * STEP_STRIDE as u32];
            self.pass(encoder, &self.wake, offset, groups);
            // A blast that has not gone off yet keeps its field as it is (as on the CPU).
            for (b, f) in self.fields.iter_mut().enumerate() {
                if block.live & (1 << b) != 0 {
                    f.encode_step(encoder);
                }
            }
            if let Some(combined) = &self.combined {
                let mut at = 0;
                for f in &self.fields {
                    let size = f.sampled_buffer().size();
                    encoder.copy_buffer_to_buffer(f.sampled_buffer(), 0, combined, at, size);
                    at += size;
                }
            }
            self.pass(encoder, &self.moving, offset, groups);
        }
        queue.write_buffer(&self.schedule, 0, &blocks);
    }

    /// Runs `count` steps (one submission).
    pub fn step(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, count: u32) {
        let mut encoder = device.create_command_encoder(&Default::default());
        self.encode_steps(device, queue, &mut encoder, count);
        queue.submit(Some(encoder.finish()));
    }

    /// The state after the steps submitted so far, read back: the fragments and every
    /// blast's speed, for [`Simulation::restore`] (a checkpoint the CPU can step on from).
    ///
    /// # Errors
    /// When a read-back fails (device lost).
    pub async fn read_checkpoint(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Checkpoint, String> {
        self.begin_checkpoint(device, queue).await
    }

    /// [`GpuSimulation::read_checkpoint`] as a future that borrows nothing: the copies are
    /// submitted now, at the step this simulation is at, and the future maps them (for a
    /// view that reads back in the background while it goes on stepping).
    pub fn begin_checkpoint(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> impl std::future::Future<Output = Result<Checkpoint, String>> + 'static {
        let sources: Vec<&wgpu::Buffer> = std::iter::once(&self.frags)
            .chain(self.fields.iter().map(GpuField::speed_buffer))
            .collect();
        let mut encoder = device.create_command_encoder(&Default::default());
        let staging: Vec<wgpu::Buffer> = sources
            .iter()
            .map(|source| {
                let buffer = device.create_buffer(&wgpu::BufferDescriptor {
                    label: Some("blastfield checkpoint read-back"),
                    size: source.size(),
                    usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                    mapped_at_creation: false,
                });
                encoder.copy_buffer_to_buffer(source, 0, &buffer, 0, source.size());
                buffer
            })
            .collect();
        queue.submit(Some(encoder.finish()));
        let (device, steps, count) = (device.clone(), self.steps, self.count as usize);
        let field_steps: Vec<u64> = self.fields.iter().map(GpuField::steps).collect();
        async move {
            let mut bytes = Vec::with_capacity(staging.len());
            for buffer in &staging {
                bytes.push(map_read(&device, buffer).await?);
            }
            let raw: Vec<FragRaw> = bytemuck::pod_collect_to_vec(&bytes[0]);
            let mut out = checkpoint_of(&raw[..count.min(raw.len())], steps);
            out.speeds = bytes[1..]
                .iter()
                .map(|b| bytemuck::pod_collect_to_vec(b))
                .collect();
            out.field_steps = field_steps;
            Ok(out)
        }
    }

    /// The transforms after the last step, read back ([`GpuSimulation::transforms`]).
    ///
    /// # Errors
    /// When the read-back fails (device lost).
    pub async fn read_transforms(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<FragmentRaw>, String> {
        let bytes = read_buffer(device, queue, &self.transforms).await?;
        let mut raw: Vec<FragmentRaw> = bytemuck::pod_collect_to_vec(&bytes);
        raw.truncate(self.count as usize);
        Ok(raw)
    }

    /// The next step's block (times, which blasts are off, their radii), and the clock moved on.
    fn next_step(&mut self) -> StepRaw {
        let start = self.time;
        let end = step_end(self.steps, self.tau);
        let mut block = StepRaw {
            start,
            end,
            ..Default::default()
        };
        for (b, blast) in self.blasts.iter().enumerate() {
            let local = end - blast.delay;
            if local >= 0.0 {
                block.live |= 1 << b;
                block.radius[b] = blast.front.radius(local);
            }
        }
        self.time = end;
        self.steps += 1;
        block
    }

    fn pass(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        pipeline: &wgpu::ComputePipeline,
        offset: [u32; 1],
        groups: u32,
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("blastfield fragments"),
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.bind_group, &offset);
        pass.dispatch_workgroups(groups, 1, 1);
    }
}

impl Resources {
    fn bind(
        &self,
        device: &wgpu::Device,
        schedule: &wgpu::Buffer,
        frags: &wgpu::Buffer,
        fields: &wgpu::Buffer,
        transforms: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        let step = wgpu::BindingResource::Buffer(wgpu::BufferBinding {
            buffer: schedule,
            offset: 0,
            size: wgpu::BufferSize::new(std::mem::size_of::<StepRaw>() as u64),
        });
        let whole = [
            &self.law,
            frags,
            &self.bodies,
            &self.wakes,
            &self.points,
            fields,
            transforms,
        ];
        let mut entries: Vec<wgpu::BindGroupEntry> = whole
            .iter()
            .zip([0u32, 2, 3, 4, 5, 6, 7])
            .map(|(b, binding)| wgpu::BindGroupEntry {
                binding,
                resource: b.as_entire_binding(),
            })
            .collect();
        entries.push(wgpu::BindGroupEntry {
            binding: 1,
            resource: step,
        });
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blastfield fragment bindings"),
            layout: &self.layout,
            entries: &entries,
        })
    }
}

/// Whether `sim` fits the GPU solver on `device`: its blasts, the storage buffers a stage may
/// bind, and every blast's `(v, ∇v)` in one binding (a grid alone is checked by
/// [`GpuField::new`]).
fn fits(device: &wgpu::Device, sim: &Simulation) -> Result<(), String> {
    let blast_count = sim.blast_count();
    if blast_count > MAX_GPU_BLASTS {
        return Err(format!(
            "the GPU solver takes at most {MAX_GPU_BLASTS} blasts, not {blast_count}"
        ));
    }
    let limits = device.limits();
    if limits.max_storage_buffers_per_shader_stage < STORAGE_BINDINGS {
        return Err(format!(
            "the GPU solver needs {STORAGE_BINDINGS} storage buffers per shader stage; this device has {}",
            limits.max_storage_buffers_per_shader_stage
        ));
    }
    let bytes: u64 = (0..blast_count)
        .map(|b| sim.field(b).grid().len() as u64 * 16)
        .sum();
    let most = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size);
    if blast_count > 1 && bytes > most {
        return Err(format!(
            "{blast_count} blasts' grids need {bytes} bytes in one storage buffer; this device allows {most}"
        ));
    }
    Ok(())
}

/// The bindings of `fragments.wgsl`: the law, the step (dynamic offset), then the storage.
fn layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let entry = buffer_entry;
    let rw = wgpu::BufferBindingType::Storage { read_only: false };
    let ro = wgpu::BufferBindingType::Storage { read_only: true };
    let uniform = wgpu::BufferBindingType::Uniform;
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("blastfield fragment layout"),
        entries: &[
            entry(0, uniform, false),
            entry(1, uniform, true),
            entry(2, rw, false),
            entry(3, ro, false),
            entry(4, ro, false),
            entry(5, ro, false),
            entry(6, ro, false),
            entry(7, rw, false),
        ],
    })
}

/// The `wake` and `move_fragments` pipelines.
fn pipelines(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
) -> (wgpu::ComputePipeline, wgpu::ComputePipeline) {
    let [wake, moving] = compute_pipelines(
        device,
        "blastfield fragments.wgsl",
        Shader::Fragments,
        layout,
        ["wake", "move_fragments"],
    );
    (wake, moving)
}

fn schedule_buffer(device: &wgpu::Device, steps: u32) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("blastfield step schedule"),
        size: u64::from(steps) * STEP_STRIDE,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// `sim`'s transforms now, in whole rows of the transform texture (at least one), the tail
/// zero as `move_fragments` leaves it.
fn initial_transforms(sim: &Simulation) -> Vec<FragmentRaw> {
    let mut out = Vec::new();
    FragmentRaw::fill_rows(&mut out, sim, sim.fragments().len(), FragmentRaw::default());
    out
}

fn law(sim: &Simulation) -> LawRaw {
    let p = sim.params();
    let mut grids = [GridRaw::default(); MAX_GPU_BLASTS];
    let mut offset = 0u32;
    for (b, grid) in grids.iter_mut().enumerate().take(sim.blast_count()) {
        let g = sim.field(b).grid();
        *grid = GridRaw {
            origin: g.origin.to_array(),
            inv_h: 1.0 / g.h,
            n: g.n as u32,
            offset,
            _pad: [0; 2],
        };
        offset += (g.n * g.n * g.n) as u32;
    }
    // The contact's coefficients as the CPU derives them (one rule, `sim::Contact`).
    let contact = Contact::of(p);
    LawRaw {
        gravity: p.gravity.to_array(),
        alpha: p.push_alpha,
        drag_k: p.drag_k,
        push_sum: u32::from(p.push_law == crate::sim::PushLaw::Sum),
        ground: u32::from(contact.ground.is_some()),
        ground_y: contact.ground.unwrap_or(p.ground),
        restitution: contact.restitution,
        friction: contact.friction,
        spin_damping: contact.spin_damping,
        rest_speed: contact.rest_speed,
        rest_accel: contact.rest_accel,
        inv_tau: 1.0 / p.tau,
        count: sim.fragments().len() as u32,
        blasts: sim.blast_count() as u32,
        max_speed: MAX_SPEED,
        drag_step: DRAG_STEP,
        max_substeps: MAX_SUBSTEPS as f32,
        support_tol: SUPPORT_TOL,
        stand_angle: STAND_ANGLE,
        down: contact.gravity,
        launch_after: sim.launch_after(),
        max_hull_edges: MAX_HULL_EDGES,
        hull_eps: HULL_EPS,
        _pad: [0; 3],
        grids,
    }
}

/// The fragments' part of a checkpoint, from their GPU blocks.
fn checkpoint_of(raw: &[FragRaw], steps: u64) -> Checkpoint {
    let mut out = Checkpoint {
        steps,
        ..Checkpoint::default()
    };
    for f in raw {
        let state = match f.state {
            0 => FragmentState::Still,
            1 => FragmentState::Moving,
            _ => FragmentState::Resting,
        };
        let still = state == FragmentState::Still;
        out.position.push(f.position.into());
        out.velocity.push(f.velocity.into());
        out.rotation.push(Quat::from_array(f.rotation));
        out.omega.push(f.omega.into());
        out.wake_time
            .push(if still { f32::NAN } else { f.wake_time });
        out.push.push(if f.has_push != 0 {
            f.push.into()
        } else {
            Vec3::NAN
        });
        out.state.push(state);
        out.peak_y.push(f.peak_y);
        out.turned.push(f.turned);
        out.reach.push(f.reach);
        out.launch.push(if f.has_launch != 0 {
            f.launch.into()
        } else {
            Vec3::NAN
        });
        out.grounded.push(f.grounded != 0);
    }
    out
}

fn frag_states(sim: &Simulation) -> Vec<FragRaw> {
    let f = sim.fragments();
    (0..f.len())
        .map(|i| FragRaw {
            position: f.position[i].to_array(),
            wake_time: if f.wake_time[i].is_finite() {
                f.wake_time[i]
            } else {
                0.0
            },
            velocity: f.velocity[i].to_array(),
            state: f.state[i] as u32,
            rotation: f.rotation[i].to_array(),
            omega: f.omega[i].to_array(),
            has_push: u32::from(f.push[i].is_finite()),
            push: if f.push[i].is_finite() {
                f.push[i].to_array()
            } else {
                [0.0; 3]
            },
            _pad: 0.0,
            launch: if f.launch[i].is_finite() {
                f.launch[i].to_array()
            } else {
                [0.0; 3]
            },
            has_launch: u32::from(f.launch[i].is_finite()),
            peak_y: f.peak_y[i],
            turned: f.turned[i],
            reach: f.reach[i],
            grounded: u32::from(f.grounded[i]),
        })
        .collect()
}

fn bodies(sim: &Simulation) -> Vec<BodyRaw> {
    let f = sim.fragments();
    (0..f.len())
        .map(|i| BodyRaw {
            rest_centre: f.rest_centre[i].to_array(),
            load: f.load[i],
            bound: f.bound_radius[i],
            first: f.point_start[i],
            end: f.point_start[i + 1],
            _pad: 0,
        })
        .collect()
}

fn wakes(sim: &Simulation) -> Vec<WakeRaw> {
    let n = sim.fragments().len();
    (0..n)
        .flat_map(|i| (0..sim.blast_count()).map(move |b| (i, b)))
        .map(|(i, b)| {
            let w = sim.wake(i, b);
            WakeRaw {
                omega: w.omega.to_array(),
                distance: w.distance,
                time: w.time,
                _pad: [0.0; 3],
            }
        })
        .collect()
}

fn points(sim: &Simulation) -> Vec<[f32; 4]> {
    sim.fragments()
        .points
        .iter()
        .map(|p| p.extend(0.0).to_array())
        .collect()
}

/// What the layout tests (`compute::tests`) compare with `fragments.wgsl`.
#[cfg(test)]
pub(super) mod tests_layout {
    use super::{BodyRaw, FragRaw, GridRaw, LawRaw, StepRaw, WakeRaw};
    use crate::sim::FragmentState;
    use std::mem::size_of;

    /// Invocations per workgroup of `wake` and `move_fragments`.
    pub const GROUP: u32 = super::GROUP;
    /// Each Rust block's size by its shader struct's name.
    pub const STRUCT_SIZES: [(&str, usize); 6] = [
        ("Grid", size_of::<GridRaw>()),
        ("Law", size_of::<LawRaw>()),
        ("Step", size_of::<StepRaw>()),
        ("Frag", size_of::<FragRaw>()),
        ("Body", size_of::<BodyRaw>()),
        ("Wake", size_of::<WakeRaw>()),
    ];
    /// The state codes the blocks carry (`FragmentState`'s discriminants).
    pub const STATES: [(&str, u32); 3] = [
        ("STILL", FragmentState::Still as u32),
        ("MOVING", FragmentState::Moving as u32),
        ("RESTING", FragmentState::Resting as u32),
    ];
}
