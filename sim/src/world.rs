//! The physics world (rapier3d): a USV hull on the water plane and a UAV at altitude `H`, with
//! fixed cylinder obstacles. Rapier works in `f32` with glam types; this module converts at its
//! boundary so that everything else stays in `f64` nalgebra.
//!
//! The USV is a dynamic box hull (2 m × 1 m × 0.5 m) with explicit mass and yaw inertia, its z
//! translation, roll and pitch locked. Every physics substep resets and applies its forces:
//! thrust from an azimuthing drive (saturated to what the hull can produce at `v_usv_max`),
//! a yaw torque that turns the hull towards the thrust, and hydrodynamic drag from the velocity
//! relative to the *true* current at the hull's position, with a linear term `α v_rel` (the
//! planner's energy model, eq. (h111), is the power of exactly this term) and a small quadratic
//! term. The UAV is a rigid body under a velocity controller with a thrust limit. Obstacles are
//! fixed cylinders; their physical radius is the safety radius less a margin, so a contact is a
//! real collision, recorded as a fault.

use models::{CurrentField, Params, Scenario};
use nalgebra::Vector2;
use rapier3d::prelude::*;

/// Position-feedback gain of the vehicles' tracking controllers (1/s).
pub const POSITION_GAIN: f64 = 4.0;

/// Fraction of a speed limit the autopilots track at most: the force loop overshoots the
/// wanted velocity by up to about 0.02% (measured: 20.004 m/s for the UAV's 20 m/s limit in a
/// Monte Carlo run), so it aims 0.1% below the limit.
pub const SPEED_CAP: f64 = 0.999;

/// Physical options of the world.
#[derive(Debug, Clone, Copy)]
pub struct WorldOptions {
    /// Physics substeps per slot.
    pub substeps: usize,
    /// USV mass (kg).
    pub usv_mass: f64,
    /// USV yaw inertia (kg m²).
    pub usv_yaw_inertia: f64,
    /// Quadratic drag coefficient (kg/m).
    pub usv_quadratic_drag: f64,
    /// UAV mass (kg).
    pub uav_mass: f64,
    /// UAV horizontal thrust limit as an acceleration (m/s²).
    pub uav_max_accel: f64,
    /// Velocity-loop gain of both controllers (1/s).
    pub velocity_gain: f64,
    /// Physical obstacle radius = safety radius − this margin (m).
    pub obstacle_margin: f64,
    /// USV thrust limit as a fraction of what the hull needs at `v_usv_max` (actuator
    /// degradation in robustness runs).
    pub usv_thrust_scale: f64,
}

impl Default for WorldOptions {
    fn default() -> Self {
        Self {
            substeps: 10,
            usv_mass: 50.0,
            usv_yaw_inertia: 20.0,
            usv_quadratic_drag: 0.5,
            uav_mass: 2.0,
            uav_max_accel: 20.0,
            velocity_gain: 12.0,
            obstacle_margin: 2.0,
            usv_thrust_scale: 1.0,
        }
    }
}

/// Measured state of both vehicles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// UAV horizontal position (m).
    pub uav: Vector2<f64>,
    /// UAV altitude (m).
    pub uav_z: f64,
    /// UAV horizontal velocity (m/s).
    pub uav_velocity: Vector2<f64>,
    /// USV position (m).
    pub usv: Vector2<f64>,
    /// USV velocity (m/s).
    pub usv_velocity: Vector2<f64>,
    /// USV heading (rad).
    pub usv_heading: f64,
}

/// What one slot of physics did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SlotPhysics {
    /// Whether the hull touched an obstacle during the slot.
    pub contact: bool,
    /// Whether the USV thrust saturated during the slot.
    pub usv_saturated: bool,
    /// Mechanical work of the USV's drive against the water (J), for comparison with (h111).
    pub usv_drive_work: f64,
}

/// The physics world.
pub struct World {
    params: Params,
    options: WorldOptions,
    pipeline: PhysicsPipeline,
    integration: IntegrationParameters,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    usv: RigidBodyHandle,
    usv_hull: ColliderHandle,
    uav: RigidBodyHandle,
    obstacles: Vec<ColliderHandle>,
    time: f64,
    /// Thrust limit of the USV drive (N).
    pub usv_max_thrust: f64,
}

fn v3(x: f64, y: f64, z: f64) -> Vec3 {
    Vec3::new(x as f32, y as f32, z as f32)
}

impl Clone for World {
    /// A copy for prediction; the pipeline (solver scratch space) is fresh.
    fn clone(&self) -> Self {
        World {
            params: self.params.clone(),
            options: self.options,
            pipeline: PhysicsPipeline::new(),
            integration: self.integration,
            islands: self.islands.clone(),
            broad_phase: self.broad_phase.clone(),
            narrow_phase: self.narrow_phase.clone(),
            bodies: self.bodies.clone(),
            colliders: self.colliders.clone(),
            impulse_joints: self.impulse_joints.clone(),
            multibody_joints: self.multibody_joints.clone(),
            soft_bodies: self.soft_bodies.clone(),
            ccd: self.ccd.clone(),
            usv: self.usv,
            usv_hull: self.usv_hull,
            uav: self.uav,
            obstacles: self.obstacles.clone(),
            time: self.time,
            usv_max_thrust: self.usv_max_thrust,
        }
    }
}

impl World {
    /// Builds the world with both vehicles at the scenario's start, at rest.
    pub fn new(scenario: &Scenario, options: WorldOptions) -> Self {
        let p = scenario.params.clone();
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let (sx, sy) = (scenario.start.x, scenario.start.y);
        let usv_body = RigidBodyBuilder::dynamic()
            .translation(v3(sx, sy, 0.0))
            .additional_mass_properties(MassProperties::new(
                Vec3::ZERO,
                options.usv_mass as f32,
                Vec3::new(
                    options.usv_yaw_inertia as f32,
                    options.usv_yaw_inertia as f32,
                    options.usv_yaw_inertia as f32,
                ),
            ))
            .locked_axes(
                LockedAxes::TRANSLATION_LOCKED_Z
                    | LockedAxes::ROTATION_LOCKED_X
                    | LockedAxes::ROTATION_LOCKED_Y,
            )
            .gravity_scale(0.0)
            .can_sleep(false)
            .build();
        let usv = bodies.insert(usv_body);
        let hull = ColliderBuilder::cuboid(1.0, 0.5, 0.25)
            .density(0.0)
            .active_events(ActiveEvents::COLLISION_EVENTS)
            .build();
        let usv_hull = colliders.insert_with_parent(hull, usv, &mut bodies);
        let uav_body = RigidBodyBuilder::dynamic()
            .translation(v3(sx, sy, p.altitude))
            .additional_mass_properties(MassProperties::new(
                Vec3::ZERO,
                options.uav_mass as f32,
                Vec3::splat(0.1),
            ))
            .locked_axes(LockedAxes::TRANSLATION_LOCKED_Z | LockedAxes::ROTATION_LOCKED)
            .gravity_scale(0.0)
            .can_sleep(false)
            .build();
        let uav = bodies.insert(uav_body);
        let obstacles = scenario
            .obstacles
            .iter()
            .map(|o| {
                let r = (o.radius - options.obstacle_margin).max(0.1);
                colliders.insert(
                    ColliderBuilder::cylinder(2.0, r as f32)
                        .position(Pose::from_parts(
                            v3(o.center.x, o.center.y, 0.0),
                            Rot3::from_rotation_x(std::f32::consts::FRAC_PI_2),
                        ))
                        .build(),
                )
            })
            .collect();
        let integration = IntegrationParameters {
            dt: (p.slot / options.substeps.max(1) as f64) as f32,
            ..IntegrationParameters::default()
        };
        let v = p.v_usv_max;
        let usv_max_thrust =
            (p.alpha * v + options.usv_quadratic_drag * v * v) * options.usv_thrust_scale;
        World {
            params: p,
            options,
            pipeline: PhysicsPipeline::new(),
            integration,
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints: MultibodyJointSet::new(),
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            usv,
            usv_hull,
            uav,
            obstacles,
            time: 0.0,
            usv_max_thrust,
        }
    }

    /// The state one slot ahead if the vehicles follow these set-points, with the planner's
    /// current model (not the truth): a copy of the world is stepped, so the prediction has the
    /// same controllers, thrust limits and inertia as the real step.
    pub fn predict(
        &self,
        model: &dyn CurrentField,
        uav_velocity: Vector2<f64>,
        usv_velocity: Vector2<f64>,
    ) -> State {
        let mut copy = self.clone();
        copy.step_slot(model, uav_velocity, usv_velocity);
        copy.state()
    }

    /// Sets the USV's thrust limit to `fraction` of what the options give it (a thrust loss,
    /// [`models::Faults`]).
    pub fn set_usv_thrust_fraction(&mut self, fraction: f64) {
        let v = self.params.v_usv_max;
        self.usv_max_thrust = (self.params.alpha * v + self.options.usv_quadratic_drag * v * v)
            * self.options.usv_thrust_scale
            * fraction;
    }

    /// Mission time (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Measures both vehicles.
    pub fn state(&self) -> State {
        let u = &self.bodies[self.usv];
        let a = &self.bodies[self.uav];
        let (ut, uv) = (u.translation(), u.linvel());
        let (at, av) = (a.translation(), a.linvel());
        let q = u.rotation();
        State {
            uav: Vector2::new(at.x as f64, at.y as f64),
            uav_z: at.z as f64,
            uav_velocity: Vector2::new(av.x as f64, av.y as f64),
            usv: Vector2::new(ut.x as f64, ut.y as f64),
            usv_velocity: Vector2::new(uv.x as f64, uv.y as f64),
            usv_heading: 2.0 * (q.z as f64).atan2(q.w as f64),
        }
    }

    /// Runs one slot: both controllers track their velocity set-points through the true
    /// `current`. Each follows the reference `p(slot start) + v_sp τ` with velocity feed-forward
    /// and position feedback (gain [`POSITION_GAIN`]), through the thrust limits.
    pub fn step_slot(
        &mut self,
        current: &dyn CurrentField,
        uav_velocity: Vector2<f64>,
        usv_velocity: Vector2<f64>,
    ) -> SlotPhysics {
        let substeps = self.options.substeps.max(1);
        let dt = self.params.slot / substeps as f64;
        let k = self.options.velocity_gain;
        let mut out = SlotPhysics::default();
        let slot_start = self.time;
        let slot_end = self.time + self.params.slot;
        let start = self.state();
        for _ in 0..substeps {
            let s = self.state();
            let tau = self.time - slot_start + dt;
            // The wanted velocity never exceeds the vehicle's speed limit (p18h), with the
            // autopilot's margin [`SPEED_CAP`].
            let clamp = |v: Vector2<f64>, max: f64| {
                if v.norm() > max {
                    v * (max / v.norm())
                } else {
                    v
                }
            };
            let want_uav = clamp(
                uav_velocity + (start.uav + uav_velocity * tau - s.uav) * POSITION_GAIN,
                self.params.v_uav_max * SPEED_CAP,
            );
            let want_usv = clamp(
                usv_velocity + (start.usv + usv_velocity * tau - s.usv) * POSITION_GAIN,
                self.params.v_usv_max * SPEED_CAP,
            );
            // UAV: force towards the wanted velocity, saturated.
            let m = self.options.uav_mass;
            let mut f = (want_uav - s.uav_velocity) * (m * k);
            let fmax = m * self.options.uav_max_accel;
            if f.norm() > fmax {
                f *= fmax / f.norm();
            }
            // USV: drag of the relative velocity, and a drive that cancels it and accelerates.
            let water = current.velocity_at(&s.usv, self.time);
            let rel = s.usv_velocity - water;
            let drag =
                -(rel * self.params.alpha + rel * (self.options.usv_quadratic_drag * rel.norm()));
            let mut thrust = (want_usv - s.usv_velocity) * (self.options.usv_mass * k) - drag;
            if thrust.norm() > self.usv_max_thrust {
                thrust *= self.usv_max_thrust / thrust.norm();
                out.usv_saturated = true;
            }
            out.usv_drive_work += thrust.dot(&rel).max(0.0) * dt;
            // Yaw torque: turn the hull towards the thrust (PD on the heading error).
            let torque = if thrust.norm() > 1e-3 {
                let want = thrust.y.atan2(thrust.x);
                let mut err = want - s.usv_heading;
                while err > std::f64::consts::PI {
                    err -= 2.0 * std::f64::consts::PI;
                }
                while err < -std::f64::consts::PI {
                    err += 2.0 * std::f64::consts::PI;
                }
                let w = self.bodies[self.usv].angvel().z as f64;
                self.options.usv_yaw_inertia * (16.0 * err - 8.0 * w)
            } else {
                0.0
            };
            {
                let b = &mut self.bodies[self.uav];
                b.reset_forces(false);
                b.add_force(v3(f.x, f.y, 0.0), true);
            }
            {
                let b = &mut self.bodies[self.usv];
                b.reset_forces(false);
                b.reset_torques(false);
                let total = thrust + drag;
                b.add_force(v3(total.x, total.y, 0.0), true);
                b.add_torque(v3(0.0, 0.0, torque), true);
            }
            self.pipeline.step(
                Vec3::ZERO,
                &self.integration,
                &mut self.islands,
                &mut self.broad_phase,
                &mut self.narrow_phase,
                &mut self.bodies,
                &mut self.colliders,
                &mut self.impulse_joints,
                &mut self.multibody_joints,
                &mut self.soft_bodies,
                &mut self.ccd,
                &(),
                &(),
            );
            self.time += dt;
            for &o in &self.obstacles {
                if let Some(pair) = self.narrow_phase.contact_pair(self.usv_hull, o)
                    && pair
                        .manifolds()
                        .iter()
                        .any(|m| m.points.iter().any(|c| c.dist <= 0.0))
                {
                    out.contact = true;
                }
            }
        }
        self.time = slot_end;
        out
    }
}
