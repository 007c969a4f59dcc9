//! [`GpuSimulation`]: a whole [`Simulation`] step on the GPU — the wake-up, every blast's
//! Douglas step and gradient ([`GpuField`]), and the fragments' motion — with the fragments'
//! transforms written into a buffer laid out as the renderer's transform texture, so that
//! nothing has to come back to the CPU per frame.

use wgpu::util::DeviceExt;

use super::blocks::{bodies, checkpoint_of, frag_states, law, points, wakes, FragRaw, StepRaw};
use super::field::GpuField;
use super::particles::GpuParticles;
use super::{buffer_entry, compute_pipelines, Shader};
use crate::gpu::readback::{map_read, read_buffer};
use crate::gpu::FragmentRaw;
use crate::sim::{step_end, Checkpoint, Front, Simulation};

/// Most blasts one GPU simulation takes (`MAX_BLASTS` in `fragments.wgsl`).
pub const MAX_GPU_BLASTS: usize = 8;
/// Invocations per workgroup of the fragment passes.
pub(super) const GROUP: u32 = 64;
/// Bytes between two steps' blocks in the step uniform (the dynamic-offset alignment every
/// device accepts).
const STEP_STRIDE: u64 = 256;
/// Storage buffers the fragment passes bind.
const STORAGE_BINDINGS: u32 = 6;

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
    /// The smoke and dust stepped beside the fragments, once attached.
    particles: Option<GpuParticles>,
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
            particles: None,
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
            if let Some(p) = &self.particles {
                p.encode(encoder, &self.bind_group, offset);
            }
        }
        queue.write_buffer(&self.schedule, 0, &blocks);
    }

    /// Steps smoke and dust beside the fragments from the next step on: an empty ring of
    /// `sim`'s `particles` slots, by its law and colours ([`GpuParticles`]).
    ///
    /// # Errors
    /// A device with fewer than eight storage buffers per shader stage (the WebGPU default).
    pub fn attach_particles(
        &mut self,
        device: &wgpu::Device,
        sim: &Simulation,
    ) -> Result<(), String> {
        let most = device.limits().max_storage_buffers_per_shader_stage;
        if most < STORAGE_BINDINGS + 2 {
            return Err(format!(
                "smoke and dust on the GPU need {} storage buffers per shader stage; this device has {most}",
                STORAGE_BINDINGS + 2
            ));
        }
        self.particles = Some(GpuParticles::new(device, &self.resources.layout, sim));
        Ok(())
    }

    /// The smoke and dust, once attached.
    pub fn particles(&self) -> Option<&GpuParticles> {
        self.particles.as_ref()
    }

    /// The smoke and dust, once attached, to emit into.
    pub fn particles_mut(&mut self) -> Option<&mut GpuParticles> {
        self.particles.as_mut()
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
