//! The blocks `shaders/fragments.wgsl` reads and writes, as Rust: the law (from the
//! parameters and `sim::Contact`), the per-fragment state, bodies and wake-ups, filled from a
//! [`Simulation`] and read back into a [`Checkpoint`]; the layout test below
//! pin each against the shader.

use glam::{Quat, Vec3};

use super::MAX_GPU_BLASTS;
use crate::sim::{
    support::{HULL_EPS, MAX_HULL_EDGES, STAND_ANGLE, SUPPORT_TOL},
    Checkpoint, Contact, FragmentState, Simulation, DRAG_STEP, MAX_SPEED, MAX_SUBSTEPS,
};

/// `Grid` in `fragments.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct GridRaw {
    pub(super) origin: [f32; 3],
    pub(super) inv_h: f32,
    pub(super) n: u32,
    pub(super) offset: u32,
    pub(super) _pad: [u32; 2],
}

/// `Law` in `fragments.wgsl`: the motion law, the ground and the blasts' grids.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct LawRaw {
    pub(super) gravity: [f32; 3],
    pub(super) alpha: f32,
    pub(super) drag_k: f32,
    pub(super) push_sum: u32,
    pub(super) ground: u32,
    pub(super) ground_y: f32,
    pub(super) restitution: f32,
    pub(super) friction: f32,
    pub(super) spin_damping: f32,
    pub(super) rest_speed: f32,
    pub(super) rest_accel: f32,
    pub(super) inv_tau: f32,
    pub(super) count: u32,
    pub(super) blasts: u32,
    pub(super) max_speed: f32,
    pub(super) drag_step: f32,
    pub(super) max_substeps: f32,
    pub(super) support_tol: f32,
    pub(super) stand_angle: f32,
    pub(super) down: f32,
    pub(super) launch_after: f32,
    pub(super) max_hull_edges: u32,
    pub(super) hull_eps: f32,
    pub(super) _pad: [u32; 3],
    pub(super) grids: [GridRaw; MAX_GPU_BLASTS],
}

/// `Step` in `fragments.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct StepRaw {
    pub(super) start: f32,
    pub(super) end: f32,
    pub(super) live: u32,
    pub(super) _pad: u32,
    pub(super) radius: [f32; MAX_GPU_BLASTS],
}

/// `Frag` in `fragments.wgsl`: what a step changes.
#[repr(C)]
#[derive(Clone, Copy, Default, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct FragRaw {
    pub(super) position: [f32; 3],
    pub(super) wake_time: f32,
    pub(super) velocity: [f32; 3],
    pub(super) state: u32,
    pub(super) rotation: [f32; 4],
    pub(super) omega: [f32; 3],
    pub(super) has_push: u32,
    pub(super) push: [f32; 3],
    pub(super) _pad: f32,
    pub(super) launch: [f32; 3],
    pub(super) has_launch: u32,
    pub(super) peak_y: f32,
    pub(super) turned: f32,
    pub(super) reach: f32,
    pub(super) grounded: u32,
}

/// `Body` in `fragments.wgsl`: what a step reads and never changes.
#[repr(C)]
#[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct BodyRaw {
    pub(super) rest_centre: [f32; 3],
    pub(super) load: f32,
    pub(super) bound: f32,
    pub(super) first: u32,
    pub(super) end: u32,
    pub(super) _pad: u32,
}

/// `Wake` in `fragments.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub(super) struct WakeRaw {
    pub(super) omega: [f32; 3],
    pub(super) distance: f32,
    pub(super) time: f32,
    pub(super) _pad: [f32; 3],
}

pub(super) fn law(sim: &Simulation) -> LawRaw {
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
pub(super) fn checkpoint_of(raw: &[FragRaw], steps: u64) -> Checkpoint {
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

pub(super) fn frag_states(sim: &Simulation) -> Vec<FragRaw> {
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

pub(super) fn bodies(sim: &Simulation) -> Vec<BodyRaw> {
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

pub(super) fn wakes(sim: &Simulation) -> Vec<WakeRaw> {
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

pub(super) fn points(sim: &Simulation) -> Vec<[f32; 4]> {
    sim.fragments()
        .points
        .iter()
        .map(|p| p.extend(0.0).to_array())
        .collect()
}

#[cfg(test)]
mod tests {
    //! The fragment passes' Rust blocks against `fragments.wgsl`, read with naga: each
    //! block's size, the transform's, the constants and the workgroup sizes the dispatches
    //! assume.
    use super::{BodyRaw, FragRaw, GridRaw, LawRaw, StepRaw, WakeRaw};
    use crate::compute::simulation::GROUP;
    use crate::compute::MAX_GPU_BLASTS;
    use crate::gpu::shader::naga_layout::{constant, module, struct_size, workgroup_size};
    use crate::gpu::shader::Shader;
    use crate::gpu::transforms::TEXELS_PER_FRAGMENT;
    use crate::sim::FragmentState;
    use std::mem::size_of;

    #[test]
    fn the_fragment_passes_are_laid_out_as_the_shader() {
        let m = module(Shader::Fragments);
        for (name, size) in [
            ("Grid", size_of::<GridRaw>()),
            ("Law", size_of::<LawRaw>()),
            ("Step", size_of::<StepRaw>()),
            ("Frag", size_of::<FragRaw>()),
            ("Body", size_of::<BodyRaw>()),
            ("Wake", size_of::<WakeRaw>()),
        ] {
            assert_eq!(struct_size(&m, name) as usize, size, "struct {name}");
        }
        assert_eq!(struct_size(&m, "Transform"), 16 * TEXELS_PER_FRAGMENT);
        assert_eq!(constant(&m, "MAX_BLASTS") as usize, MAX_GPU_BLASTS);
        for (name, state) in [
            ("STILL", FragmentState::Still),
            ("MOVING", FragmentState::Moving),
            ("RESTING", FragmentState::Resting),
        ] {
            assert_eq!(constant(&m, name), state as u32, "const {name}");
        }
        for entry in ["wake", "move_fragments"] {
            assert_eq!(workgroup_size(&m, entry), [GROUP, 1, 1], "{entry}");
        }
    }
}
