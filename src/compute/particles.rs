//! Smoke and dust stepped on the GPU beside a [`super::GpuSimulation`]: a ring of particle
//! slots that `step_particles` (`shaders/fragments.wgsl`) moves by the law of
//! [`crate::sim::particles`] in the GPU's own fields, after each step's fragments, writing each
//! slot's billboard into a buffer the renderer draws as its instances. The CPU writes the
//! newborns into the ring ([`GpuParticles::emit`]; the oldest give way once it is full) and
//! reads nothing back. `tests/compute_particles.rs` holds it to the CPU's law.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use super::simulation::GROUP;
use super::{buffer_entry, MAX_GPU_BLASTS};
use crate::gpu::readback::read_buffer;
use crate::gpu::shader::Shader;
use crate::sim::particles::{ParticleKind, ParticleLaw, Particles, FADE_IN};
use crate::sim::smoke::{colours, Birth, Births, ParticleRow, EMBER_SHARE, MAX_OPACITY};
use crate::sim::{step_end, FragmentState, Front, Simulation};

/// The shader's `EMPTY` kind: a slot with no particle.
const EMPTY: u32 = 2;

/// The particle law as `step_particles` reads it (`ParticleLaw` in the shader).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub(super) struct ParticleLawRaw {
    gravity: [f32; 3],
    air_share: f32,
    smoke_tau: f32,
    dust_tau: f32,
    smoke_keep: f32,
    dust_keep: f32,
    buoyancy: f32,
    cooling: f32,
    life: f32,
    dt: f32,
    ground: u32,
    ground_y: f32,
    growth: f32,
    capacity: u32,
    fade_in: f32,
    ember_share: f32,
    max_opacity: f32,
    _pad: f32,
    smoke_rgb: [f32; 4],
    dust_rgb: [f32; 4],
    ember_rgb: [f32; 4],
    points: [[f32; 4]; MAX_GPU_BLASTS],
}

/// One slot of the ring (`Particle` in the shader).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct ParticleSlot {
    position: [f32; 3],
    age: f32,
    velocity: [f32; 3],
    size: f32,
    kind: u32,
    /// Steps to wait before its first: born that many steps into the batch it is written in.
    wait: u32,
    _pad: [u32; 2],
}

impl ParticleSlot {
    /// A particle born `wait` steps into the next batch: `kind` at `p` moving at `v`, of half
    /// width `size`.
    pub fn born(kind: ParticleKind, p: Vec3, v: Vec3, size: f32, wait: u32) -> Self {
        Self {
            position: p.to_array(),
            velocity: v.to_array(),
            size,
            kind: kind as u32,
            wait,
            ..Self::default()
        }
    }
}

/// The newborns of the GPU's steps, found on the CPU without reading anything back: the
/// fragments a front reaches in a step (as the `wake` pass decides it, from the same
/// distances and radii: distance ≤ the front's radius at the step's end, blasts in order)
/// give off their cracks' dust and smoke where they rest; the fading fireballs their smoke
/// ([`Births`], as on the CPU). Strikes on the ground are not seen: the GPU's contacts stay
/// on the GPU.
struct GpuBirths {
    births: Births,
    /// Fragment i's distance to blast b, at i · blasts + b.
    distances: Vec<f32>,
    woken: Vec<bool>,
    centres: Vec<Vec3>,
    reach: Vec<f32>,
    blasts: Vec<(Front, f32)>,
    tau: f32,
    steps: u64,
    life: f32,
    /// The simulated time by which every particle born so far has died.
    alive_until: f32,
    born: Vec<Birth>,
    /// Each blast's front radius at the step's end, once it has gone off (kept between calls).
    radii: Vec<Option<f32>>,
}

impl GpuBirths {
    fn new(sim: &Simulation) -> Self {
        let f = sim.fragments();
        let blasts = sim.blast_count();
        let distances = (0..f.len())
            .flat_map(|i| (0..blasts).map(move |b| sim.wake(i, b).distance))
            .collect();
        Self {
            births: Births::new(sim),
            distances,
            woken: f.state.iter().map(|&s| s != FragmentState::Still).collect(),
            centres: f.position.clone(),
            reach: f.area.iter().map(|a| libm::sqrtf(a.max(0.0))).collect(),
            blasts: (0..blasts)
                .map(|b| (sim.front(b), sim.blast(b).delay))
                .collect(),
            tau: sim.params().tau,
            steps: sim.steps(),
            life: ParticleLaw::for_simulation(sim).life,
            alive_until: f32::NEG_INFINITY,
            born: Vec::new(),
            radii: Vec::new(),
        }
    }

    /// The newborns of the next `count` steps of `sim`'s GPU copy, each waiting for its step.
    fn next(&mut self, sim: &Simulation, count: u32) -> Vec<ParticleSlot> {
        let mut slots = Vec::new();
        let blasts = self.blasts.len();
        for s in 0..count {
            let end = step_end(self.steps, self.tau);
            self.steps += 1;
            self.radii.clear();
            self.radii.extend(
                self.blasts
                    .iter()
                    .map(|(front, delay)| (end - delay >= 0.0).then(|| front.radius(end - delay))),
            );
            let radii = &self.radii;
            for i in 0..self.woken.len() {
                if self.woken[i] {
                    continue;
                }
                let d = &self.distances[i * blasts..(i + 1) * blasts];
                if d.iter()
                    .zip(radii.iter())
                    .any(|(&d, r)| r.is_some_and(|r| d <= r))
                {
                    self.woken[i] = true;
                    let (p, reach) = (self.centres[i], self.reach[i]);
                    self.births.crack(i, p, Vec3::ZERO, reach, &mut self.born);
                }
            }
            self.births.fireballs(sim, end, self.tau, &mut self.born);
            if !self.born.is_empty() {
                self.alive_until = end + self.life;
            }
            slots.extend(
                self.born
                    .drain(..)
                    .filter(|b| b.1.is_finite() && b.2.is_finite())
                    .map(|(kind, p, v, size)| ParticleSlot::born(kind, p, v, size, s)),
            );
        }
        slots
    }
}

/// The ring of particle slots on the GPU, its law and its billboards.
pub struct GpuParticles {
    capacity: u32,
    /// Who is born at each step (none for the tests' own clouds).
    births: Option<GpuBirths>,
    /// The slot the next newborn takes.
    head: u32,
    slots: wgpu::Buffer,
    rows: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    pipeline: wgpu::ComputePipeline,
}

impl GpuParticles {
    /// An empty ring of `sim`'s `particles` slots (one at least), by `sim`'s law and colours;
    /// `fragments` is the layout of the step's bind group 0 (the fields, the step block).
    pub(super) fn new(
        device: &wgpu::Device,
        fragments: &wgpu::BindGroupLayout,
        sim: &Simulation,
    ) -> Self {
        use wgpu::util::DeviceExt;
        let capacity = sim.params().particles.max(1);
        let law = law_raw(sim, capacity);
        let law = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("blastfield particle law"),
            contents: bytemuck::bytes_of(&law),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let empty = ParticleSlot {
            kind: EMPTY,
            ..ParticleSlot::default()
        };
        let slots = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("blastfield particle slots"),
            contents: bytemuck::cast_slice(&vec![empty; capacity as usize]),
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
        });
        let rows = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("blastfield particle billboards"),
            size: u64::from(capacity) * std::mem::size_of::<ParticleRow>() as u64,
            usage: wgpu::BufferUsages::STORAGE
                | wgpu::BufferUsages::VERTEX
                | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let layout = layout(device);
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blastfield particle bindings"),
            layout: &layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: law.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: slots.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: rows.as_entire_binding(),
                },
            ],
        });
        let pipeline = pipeline(device, fragments, &layout);
        Self {
            capacity,
            births: Some(GpuBirths::new(sim)),
            head: 0,
            slots,
            rows,
            bind_group,
            pipeline,
        }
    }

    /// Slots in the ring.
    pub fn capacity(&self) -> u32 {
        self.capacity
    }

    /// Writes `born` into the ring from its head on, over the oldest once it is full (the last
    /// `capacity` of them when there are more). Takes effect with the next submission.
    pub fn emit(&mut self, queue: &wgpu::Queue, born: &[ParticleSlot]) {
        let cap = self.capacity as usize;
        let born = &born[born.len().saturating_sub(cap)..];
        let mut left = born;
        while !left.is_empty() {
            let at = self.head as usize;
            let n = left.len().min(cap - at);
            let bytes: &[u8] = bytemuck::cast_slice(&left[..n]);
            let offset = (at * std::mem::size_of::<ParticleSlot>()) as u64;
            queue.write_buffer(&self.slots, offset, bytes);
            self.head = ((at + n) % cap) as u32;
            left = &left[n..];
        }
    }

    /// Writes the newborns of the next `count` steps (the cracks the fronts reach, the fading
    /// fireballs of `sim`, the session's simulation this GPU copy was made from), each waiting
    /// for its step: call it before those steps are recorded.
    pub fn emit_births(&mut self, queue: &wgpu::Queue, sim: &Simulation, count: u32) {
        if let Some(b) = &mut self.births {
            let born = b.next(sim, count);
            self.emit(queue, &born);
        }
    }

    /// The simulated time (s) by which every particle born so far has died (−∞: none born).
    pub fn alive_until(&self) -> f32 {
        self.births
            .as_ref()
            .map_or(f32::NEG_INFINITY, |b| b.alive_until)
    }

    /// Writes the CPU's `particles` as they are, and no births from now on (for the tests:
    /// the same cloud on both).
    pub fn emit_cpu(&mut self, queue: &wgpu::Queue, particles: &Particles) {
        self.births = None;
        let born: Vec<ParticleSlot> = (0..particles.len())
            .map(|i| ParticleSlot {
                age: particles.ages[i],
                ..ParticleSlot::born(
                    particles.kinds[i],
                    particles.positions[i],
                    particles.velocities[i],
                    particles.sizes[i],
                    0,
                )
            })
            .collect();
        self.emit(queue, &born);
    }

    /// Records one step of every slot (after the step's fragments, with its bind group 0 at
    /// `offset`).
    pub(super) fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        step: &wgpu::BindGroup,
        offset: [u32; 1],
    ) {
        let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some("blastfield particles"),
            timestamp_writes: None,
        });
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, step, &offset);
        pass.set_bind_group(1, &self.bind_group, &[]);
        pass.dispatch_workgroups(self.capacity.div_ceil(GROUP), 1, 1);
    }

    /// The billboards after the last step, one per slot ([`ParticleRow`]s, zero for an empty
    /// slot), as `VERTEX`: the renderer's instances.
    pub fn rows(&self) -> (&wgpu::Buffer, u32) {
        (&self.rows, self.capacity)
    }

    /// The billboards read back (for the tests).
    ///
    /// # Errors
    /// When the read-back fails (device lost).
    pub async fn read_rows(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
    ) -> Result<Vec<ParticleRow>, String> {
        let bytes = read_buffer(device, queue, &self.rows).await?;
        Ok(bytemuck::pod_collect_to_vec(&bytes))
    }
}

/// `sim`'s particle law and colours for a ring of `capacity` slots.
fn law_raw(sim: &Simulation, capacity: u32) -> ParticleLawRaw {
    let law = ParticleLaw::for_simulation(sim);
    let dt = sim.params().tau;
    let keep = |tau: f32| libm::expf(-dt / tau.max(1e-9));
    let [smoke, dust, ember] = colours(sim.params().particle_palette);
    let mut points = [[0.0; 4]; MAX_GPU_BLASTS];
    for (b, p) in points.iter_mut().enumerate().take(sim.blast_count()) {
        *p = sim.blast(b).point.extend(0.0).to_array();
    }
    ParticleLawRaw {
        gravity: law.gravity.to_array(),
        air_share: law.air_share,
        smoke_tau: law.smoke_drag_time,
        dust_tau: law.dust_drag_time,
        smoke_keep: keep(law.smoke_drag_time),
        dust_keep: keep(law.dust_drag_time),
        buoyancy: law.buoyancy,
        cooling: -3.0 / law.life.max(1e-6),
        life: law.life,
        dt,
        ground: u32::from(law.ground.is_some()),
        ground_y: law.ground.unwrap_or(0.0),
        growth: law.growth,
        capacity,
        fade_in: FADE_IN,
        ember_share: EMBER_SHARE,
        max_opacity: MAX_OPACITY,
        _pad: 0.0,
        smoke_rgb: smoke.extend(0.0).to_array(),
        dust_rgb: dust.extend(0.0).to_array(),
        ember_rgb: ember.extend(0.0).to_array(),
        points,
    }
}

/// Group 1 of `step_particles`: the law, the slots, the billboards.
fn layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let rw = wgpu::BufferBindingType::Storage { read_only: false };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("blastfield particle layout"),
        entries: &[
            buffer_entry(0, wgpu::BufferBindingType::Uniform, false),
            buffer_entry(1, rw, false),
            buffer_entry(2, rw, false),
        ],
    })
}

fn pipeline(
    device: &wgpu::Device,
    fragments: &wgpu::BindGroupLayout,
    particles: &wgpu::BindGroupLayout,
) -> wgpu::ComputePipeline {
    let module = Shader::Fragments.module(device, "blastfield fragments.wgsl (particles)");
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("blastfield particles"),
        bind_group_layouts: &[Some(fragments), Some(particles)],
        immediate_size: 0,
    });
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("step_particles"),
        layout: Some(&layout),
        module: &module,
        entry_point: Some("step_particles"),
        compilation_options: Default::default(),
        cache: None,
    })
}

#[cfg(test)]
mod tests {
    use super::{ParticleLawRaw, ParticleSlot, EMPTY};
    use crate::compute::simulation::GROUP;
    use crate::gpu::shader::naga_layout::{constant, module, struct_size, workgroup_size};
    use crate::gpu::shader::Shader;
    use crate::sim::particles::ParticleKind;
    use crate::sim::smoke::ParticleRow;
    use std::mem::size_of;

    #[test]
    fn the_particle_pass_is_laid_out_as_the_shader() {
        let m = module(Shader::Fragments);
        for (name, size) in [
            ("ParticleLaw", size_of::<ParticleLawRaw>()),
            ("Particle", size_of::<ParticleSlot>()),
            ("ParticleRow", size_of::<ParticleRow>()),
        ] {
            assert_eq!(struct_size(&m, name) as usize, size, "struct {name}");
        }
        assert_eq!(constant(&m, "SMOKE"), ParticleKind::Smoke as u32);
        assert_eq!(constant(&m, "DUST"), ParticleKind::Dust as u32);
        assert_eq!(constant(&m, "EMPTY"), EMPTY);
        assert_eq!(workgroup_size(&m, "step_particles"), [GROUP, 1, 1]);
    }
}
