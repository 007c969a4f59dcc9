//! The state stepping changes, taken and put back: a [`Checkpoint`] (the GPU solver hands
//! its state back as one; a lost device resumes from it), and the hash of the state the
//! golden tests compare.

use glam::{Quat, Vec3};

use super::clock::step_time;
use super::fragment::FragmentState;
use super::simulation::{next_generation, Simulation};

/// What stepping changes in a [`Simulation`], at a whole step: the fragments' motion state and
/// every blast's speed field. [`Simulation::checkpoint`] takes one, [`Simulation::restore`]
/// puts it back; a solver that steps elsewhere (the GPU) hands its state back as one.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Checkpoint {
    /// Steps taken.
    pub steps: u64,
    /// Fragment centres (m).
    pub position: Vec<Vec3>,
    /// Fragment velocities (m/s).
    pub velocity: Vec<Vec3>,
    /// Orientations relative to the rest pose.
    pub rotation: Vec<Quat>,
    /// Angular velocities (rad/s).
    pub omega: Vec<Vec3>,
    /// Life-cycle states.
    pub state: Vec<FragmentState>,
    /// When each fragment woke (s), NaN while still.
    pub wake_time: Vec<f32>,
    /// The push at the end of the last step (m/s²), NaN before the first after waking.
    pub push: Vec<Vec3>,
    /// Highest centre heights so far (m).
    pub peak_y: Vec<f32>,
    /// Rotation since waking, ∫|ω| dt (rad).
    pub turned: Vec<f32>,
    /// Farthest distances from rest so far (m).
    pub reach: Vec<f32>,
    /// Launch velocities (m/s), NaN until taken.
    pub launch: Vec<Vec3>,
    /// Touching the ground at the last step.
    pub grounded: Vec<bool>,
    /// Every blast's speed at every node.
    pub speeds: Vec<Vec<f32>>,
    /// Every blast's field steps (fewer than `steps` for a blast that went off late).
    pub field_steps: Vec<u64>,
}

impl Simulation {
    /// The state stepping has changed, to [`Simulation::restore`] later.
    pub fn checkpoint(&self) -> Checkpoint {
        let f = &self.fragments;
        Checkpoint {
            steps: self.steps,
            position: f.position.clone(),
            velocity: f.velocity.clone(),
            rotation: f.rotation.clone(),
            omega: f.omega.clone(),
            state: f.state.clone(),
            wake_time: f.wake_time.clone(),
            push: f.push.clone(),
            peak_y: f.peak_y.clone(),
            turned: f.turned.clone(),
            reach: f.reach.clone(),
            launch: f.launch.clone(),
            grounded: f.grounded.clone(),
            speeds: self
                .blasts
                .iter()
                .map(|b| b.field.speed().to_vec())
                .collect(),
            field_steps: self.blasts.iter().map(|b| b.field.steps()).collect(),
        }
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
        let lengths = [
            c.position.len(),
            c.velocity.len(),
            c.rotation.len(),
            c.omega.len(),
            c.state.len(),
            c.wake_time.len(),
            c.push.len(),
            c.peak_y.len(),
            c.turned.len(),
            c.reach.len(),
            c.launch.len(),
            c.grounded.len(),
        ];
        if lengths.iter().any(|&l| l != n) {
            return Err(format!(
                "a checkpoint of {lengths:?} fragments for a simulation of {n}"
            ));
        }
        if c.speeds.len() != self.blasts.len()
            || c.field_steps.len() != self.blasts.len()
            || c.speeds
                .iter()
                .zip(&self.blasts)
                .any(|(s, b)| s.len() != b.field.speed().len())
        {
            return Err("the checkpoint's fields do not match this simulation's grids".into());
        }
        if !c.position.iter().chain(&c.velocity).all(|v| v.is_finite()) {
            return Err("the checkpoint holds a non-finite position or velocity".into());
        }
        self.generation = next_generation();
        let f = &mut self.fragments;
        f.position.clone_from(&c.position);
        f.velocity.clone_from(&c.velocity);
        f.rotation.clone_from(&c.rotation);
        f.omega.clone_from(&c.omega);
        f.state.clone_from(&c.state);
        f.wake_time.clone_from(&c.wake_time);
        f.push.clone_from(&c.push);
        f.peak_y.clone_from(&c.peak_y);
        f.turned.clone_from(&c.turned);
        f.reach.clone_from(&c.reach);
        f.launch.clone_from(&c.launch);
        f.grounded.clone_from(&c.grounded);
        self.steps = c.steps;
        self.time = step_time(c.steps, self.params.tau);
        for ((blast, speed), &steps) in self.blasts.iter_mut().zip(&c.speeds).zip(&c.field_steps) {
            blast.field.restore(speed, steps)?;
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
