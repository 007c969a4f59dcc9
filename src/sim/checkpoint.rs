//! The state stepping changes, taken and put back: a [`Checkpoint`] (the GPU solver hands
//! its state back as one; a lost device resumes from it), and the hash of the state the
//! golden tests compare.

use glam::{Quat, Vec3};

use super::clock::step_time;
use super::fragment::FragmentState;
use super::simulation::{next_generation, Simulation};

/// Declares [`Checkpoint`] with one `Vec` per fragment motion field named here, and the
/// copies between it and [`super::Fragments`]: each field is listed once, so a new one
/// cannot be left out of the checkpoint, the restore or the length check.
macro_rules! motion_state {
    ($($(#[$doc:meta])* $name:ident: $ty:ty,)*) => {
        /// What stepping changes in a [`Simulation`], at a whole step: the fragments' motion
        /// state and every blast's speed field. [`Simulation::checkpoint`] takes one,
        /// [`Simulation::restore`] puts it back; a solver that steps elsewhere (the GPU) hands
        /// its state back as one.
        #[derive(Clone, Debug, Default, PartialEq)]
        pub struct Checkpoint {
            /// Steps taken.
            pub steps: u64,
            $($(#[$doc])* pub $name: Vec<$ty>,)*
            /// Every blast's speed at every node.
            pub speeds: Vec<Vec<f32>>,
            /// Every blast's field steps (fewer than `steps` for a blast that went off late).
            pub field_steps: Vec<u64>,
        }

        impl Checkpoint {
            /// `f`'s motion state, with `steps` and no fields.
            fn of_motion(f: &super::Fragments, steps: u64) -> Self {
                Self {
                    steps,
                    $($name: f.$name.clone(),)*
                    speeds: Vec::new(),
                    field_steps: Vec::new(),
                }
            }

            /// The length of each motion field (one per fragment in a whole checkpoint).
            fn motion_lengths(&self) -> Vec<usize> {
                vec![$(self.$name.len()),*]
            }

            /// Copies the motion state into `f`.
            fn put_motion(&self, f: &mut super::Fragments) {
                $(f.$name.clone_from(&self.$name);)*
            }
        }
    };
}

motion_state! {
    /// Fragment centres (m).
    position: Vec3,
    /// Fragment velocities (m/s).
    velocity: Vec3,
    /// Orientations relative to the rest pose.
    rotation: Quat,
    /// Angular velocities (rad/s).
    omega: Vec3,
    /// Life-cycle states.
    state: FragmentState,
    /// When each fragment woke (s), NaN while still.
    wake_time: f32,
    /// The push at the end of the last step (m/s²), NaN before the first after waking.
    push: Vec3,
    /// Highest centre heights so far (m).
    peak_y: f32,
    /// Rotation since waking, ∫|ω| dt (rad).
    turned: f32,
    /// Farthest distances from rest so far (m).
    reach: f32,
    /// Launch velocities (m/s), NaN until taken.
    launch: Vec3,
    /// Touching the ground at the last step.
    grounded: bool,
}

impl Simulation {
    /// The state stepping has changed, to [`Simulation::restore`] later.
    pub fn checkpoint(&self) -> Checkpoint {
        Checkpoint {
            speeds: self
                .blasts
                .iter()
                .map(|b| b.field.speed().to_vec())
                .collect(),
            field_steps: self.blasts.iter().map(|b| b.field.steps()).collect(),
            ..Checkpoint::of_motion(&self.fragments, self.steps)
        }
    }

    /// The fragments' motion state alone, without the fields: what a copy stepped elsewhere
    /// (another thread) hands back every frame, a fraction of [`Simulation::checkpoint`]'s
    /// size (a 65³ field is 1.1 MB). [`Simulation::restore`] then leaves the fields as they
    /// are.
    pub fn motion_checkpoint(&self) -> Checkpoint {
        Checkpoint::of_motion(&self.fragments, self.steps)
    }

    /// Puts the simulation in the state of `c`, taken from this simulation or one built
    /// alike (the same fragments, blasts and parameters) after `c.steps` steps: the time and
    /// the fronts' wake-up cursors follow from the step count. The clock's carried remainder
    /// is kept. Stepping on then runs as it would have from there.
    ///
    /// # Errors
    /// `c` has other counts of fragments, blasts or grid nodes, or a non-finite position or
    /// velocity; nothing changes then.
    pub fn restore(&mut self, c: &Checkpoint) -> Result<(), String> {
        let n = self.fragments.len();
        let lengths = c.motion_lengths();
        if lengths.iter().any(|&l| l != n) {
            return Err(format!(
                "a checkpoint of {lengths:?} fragments for a simulation of {n}"
            ));
        }
        let motion_only = c.speeds.is_empty() && c.field_steps.is_empty();
        let fields_differ = c.speeds.len() != self.blasts.len()
            || c.field_steps.len() != self.blasts.len()
            || c.speeds
                .iter()
                .zip(&self.blasts)
                .any(|(s, b)| s.len() != b.field.speed().len());
        if !motion_only && fields_differ {
            return Err("the checkpoint's fields do not match this simulation's grids".into());
        }
        if !c.position.iter().chain(&c.velocity).all(|v| v.is_finite()) {
            return Err("the checkpoint holds a non-finite position or velocity".into());
        }
        self.generation = next_generation();
        c.put_motion(&mut self.fragments);
        self.steps = c.steps;
        self.time = step_time(c.steps, self.params.tau);
        for (i, blast) in self.blasts.iter_mut().enumerate() {
            if !motion_only {
                blast.field.restore(&c.speeds[i], c.field_steps[i])?;
            }
            let local = self.time - blast.spec.delay;
            blast.reached = if c.steps == 0 || local < 0.0 {
                0
            } else {
                let radius = blast.front.radius(local);
                blast.distance.partition_point(|&d| d <= radius)
            };
        }
        Ok(())
    }

    /// FNV-1a hash over the bits of every fragment's pose and velocity, its state, and every
    /// field value: equal hashes mean bit-identical state.
    pub fn state_hash(&self) -> u64 {
        let mut h = Fnv::default();
        let f = &self.fragments;
        for i in 0..f.len() {
            h.vec3(f.position[i]);
            h.vec3(f.velocity[i]);
            h.floats(&f.rotation[i].to_array());
            h.vec3(f.omega[i]);
            h.byte(f.state[i] as u8);
        }
        for b in &self.blasts {
            h.floats(b.field.speed());
        }
        h.floats(&[self.time]);
        h.0
    }
}

/// 64-bit FNV-1a.
struct Fnv(u64);

impl Default for Fnv {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv {
    fn byte(&mut self, b: u8) {
        self.0 = (self.0 ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    fn floats(&mut self, xs: &[f32]) {
        for x in xs {
            for b in x.to_bits().to_le_bytes() {
                self.byte(b);
            }
        }
    }
    fn vec3(&mut self, v: Vec3) {
        self.floats(&v.to_array());
    }
}
