use crate::{
    ClothModel, CoarseError, Contact, Integrator, SimParams, SimStats, State, StrainLimit, Substeps, System, Vec3,
    stable_dt,
};

/// What the caller does around each substep: move kinematic particles before it,
/// resolve collisions after it. The cloth calls these; it knows nothing of obstacles.
pub trait StepHook {
    /// Called before a substep starting at time `t_s` of length `h_s`: set positions and
    /// velocities of kinematic particles here (they then move along that velocity).
    fn before_substep(&mut self, t_s: f64, h_s: f32, state: &mut State) {
        let _ = (t_s, h_s, state);
    }

    /// Called after a substep ending at `t_s`: project penetrating particles out, fix
    /// their velocities, and push a [`Contact`] per touching particle into `contacts`
    /// (cleared before the call); the next substep applies friction at them.
    fn after_substep(&mut self, t_s: f64, state: &mut State, contacts: &mut Vec<Contact>) {
        let _ = (t_s, state, contacts);
    }

    /// Called after the strain limiter that follows collision has moved the particles
    /// in `moved` (indices, ascending) from `before` (positions as collision left
    /// them): project those it carried into an obstacle back out, as
    /// [`StepHook::after_substep`] does, updating or adding their [`Contact`]s in
    /// `contacts` (one per particle). The limiter slides held cloth along its
    /// surface and hands what a held end cannot take to a free end, and neither move
    /// looks at the obstacle; without this pass those particles end the substep
    /// inside it.
    fn after_limit(
        &mut self,
        t_s: f64,
        state: &mut State,
        before: &[Vec3],
        moved: &[u32],
        contacts: &mut Vec<Contact>,
    ) {
        let _ = (t_s, state, before, moved, contacts);
    }
}

/// A hook that does nothing: free cloth in empty space.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoHook;

impl StepHook for NoHook {}

/// What one call to [`Cloth::step`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepReport {
    /// Substeps planned (before any halving).
    pub substeps: u32,
    /// Planned substep length (s).
    pub substep_s: f32,
    /// 1 when a substep of this step blew up and the step was redone with halving.
    pub recoveries: u32,
    /// Largest structural strain at the end of the step.
    pub max_strain: f32,
    /// Structural springs stretched beyond [`OVERSTRETCHED`] at the end of the step:
    /// no cloth stretches that far, so something (a body, a pin) is tearing it apart.
    /// The step itself succeeded; this reports what it could not prevent.
    pub overstretched: u32,
    /// CG iterations of the last substep (implicit integrator only).
    pub solver_iterations: u32,
}

/// The strain (dimensionless) past which a structural spring counts as overstretched
/// in [`StepReport::overstretched`]: 0.5. Woven cloth tears at 20–30%; the strain
/// limiter holds 8%, so a spring at 50% is held apart by something the cloth cannot
/// resist (measured: the long skirt between the legs in the CMU 05_06 dance, 220%).
pub const OVERSTRETCHED: f32 = 0.5;

/// One simulated garment: model, state, integrator and the safety net around it.
#[derive(Debug)]
pub struct Cloth {
    model: ClothModel,
    params: SimParams,
    state: State,
    integrator: Box<dyn Integrator>,
    contacts: Vec<Contact>,
    saved: State,
    saved_contacts: Vec<Contact>,
    /// Per particle, the normal of its contact this substep (zero when free).
    held: Vec<Vec3>,
    /// Positions before the strain limiter that follows collision (m).
    before_limit: Vec<Vec3>,
    /// Scratch of the strain limiter: the pass each particle last moved in.
    moved_in: Vec<u32>,
    /// Particles that limiter moved.
    moved: Vec<u32>,
    /// Per structural spring, its squared length before this substep's integration (m²).
    len2_before: Vec<f32>,
    time_s: f64,
    stats: SimStats,
    dt_scale: f32,
    clean_steps: u32,
}

/// Most strain-limiter passes [`Cloth::restart`] runs on the state it is given. The
/// limiter stops early once a pass moves nothing.
pub const RESTART_LIMIT_PASSES: u32 = 500;

/// An error unless `state` has one finite position and velocity per particle.
fn check_state(state: &State, n_particles: usize) -> Result<(), CoarseError> {
    if state.x.len() != n_particles || state.v.len() != n_particles {
        return Err(CoarseError::NoSuchParticle { index: state.x.len().max(state.v.len()), n_particles });
    }
    if let Some(i) = state.x.iter().chain(&state.v).position(|p| !p.iter().all(|c| c.is_finite())) {
        return Err(CoarseError::BadParameter {
            name: if i < n_particles { "state.x" } else { "state.v" },
            value: f32::NAN,
            expected: "finite positions and velocities",
        });
    }
    Ok(())
}

/// Clean steps after a recovery before the substep may double back (half a second at
/// 60 steps per second).
const RECOVERY_HOLD_STEPS: u32 = 30;

impl Cloth {
    /// A cloth from a model and an initial state, with the given parameters.
    pub fn new(model: ClothModel, state: State, params: SimParams) -> Result<Cloth, CoarseError> {
        params.validate()?;
        let n_particles = model.n_particles();
        check_state(&state, n_particles)?;
        let integrator = params.integrator.build(n_particles, model.springs.len());
        Ok(Cloth {
            saved: state.clone(),
            state,
            model,
            params,
            integrator,
            contacts: Vec::new(),
            saved_contacts: Vec::new(),
            held: Vec::new(),
            before_limit: Vec::new(),
            moved_in: Vec::new(),
            moved: Vec::new(),
            len2_before: Vec::new(),
            time_s: 0.0,
            stats: SimStats::default(),
            dt_scale: 1.0,
            clean_steps: 0,
        })
    }

    /// The particle model.
    pub fn model(&self) -> &ClothModel {
        &self.model
    }

    /// Mutable model (to make particles kinematic, say).
    pub fn model_mut(&mut self) -> &mut ClothModel {
        &mut self.model
    }

    /// Current positions and velocities.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Mutable state, for teleports and hard corrections between steps.
    pub fn state_mut(&mut self) -> &mut State {
        &mut self.state
    }

    /// Starts the cloth afresh from `state` after a step that failed with
    /// [`CoarseError::Unrecoverable`] (the caller's last resort, say the garment put
    /// back on the body in its rest shape): the failed step of `dt_s` counts as taken,
    /// so the clock moves on by it; the contacts are dropped; and the substep goes back
    /// to the planned one, since the halvings were spent on the state given up. With
    /// strain limiting on, the limiter then runs to convergence (at most
    /// [`RESTART_LIMIT_PASSES`] passes) on the positions given: a garment put back on a
    /// posed body by its rest anchors is stretched where the body parts under it moved
    /// apart (the pants' crotch in a stride, 200%), and that stretch would be a blow-up
    /// of its own. Counted in [`SimStats::restarts`]. `state` must have one finite
    /// position and velocity per particle.
    pub fn restart(&mut self, state: State, dt_s: f32) -> Result<(), CoarseError> {
        check_state(&state, self.model.n_particles())?;
        if !(dt_s.is_finite() && dt_s >= 0.0) {
            return Err(CoarseError::BadParameter { name: "dt_s", value: dt_s, expected: "finite and >= 0" });
        }
        self.state = state;
        if let Some(limit) = self.params.strain_limit {
            let limit = StrainLimit { iterations: RESTART_LIMIT_PASSES, ..limit };
            self.stats.strain_corrections +=
                limit_strain(&self.model, &mut self.state, limit, None, &mut self.moved_in);
        }
        self.saved.copy_from(&self.state);
        self.contacts.clear();
        self.saved_contacts.clear();
        self.time_s += f64::from(dt_s);
        self.dt_scale = 1.0;
        self.clean_steps = 0;
        self.stats.restarts += 1;
        Ok(())
    }

    /// The parameters.
    pub fn params(&self) -> &SimParams {
        &self.params
    }

    /// Contacts found after the last substep.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Simulated time (s).
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// Counters since creation.
    pub fn stats(&self) -> SimStats {
        self.stats
    }

    /// How a step of `dt_s` is split: `(substeps, substep length)`.
    pub fn plan(&self, dt_s: f32) -> (u32, f32) {
        let dt_s = dt_s.max(0.0);
        let n = match self.params.substeps {
            Substeps::Fixed(n) => n.max(1),
            Substeps::Auto { safety } => {
                let limit = stable_dt(
                    self.params.integrator,
                    self.model.max_angular_frequency(),
                    self.model.material().damping_ratio,
                ) * safety;
                let limit = limit.min(self.params.implicit_max_dt_s.max(1e-6));
                (dt_s / limit).ceil().clamp(1.0, 100_000.0) as u32
            }
        };
        (n, dt_s / n as f32)
    }

    /// Advances the cloth by `dt_s` seconds in substeps, calling `hook` around each.
    ///
    /// Recovery policy: the state at the start of the step is the last good state. A
    /// substep that blows up (see [`crate::BlowUpLimits`]) sends the cloth back to it,
    /// and the whole step is redone with half the substep, as often as `max_halvings`
    /// allows. (Reverting only the failing substep is not enough: an unstable mode grows
    /// for several substeps before any bound trips, so the substep before is already
    /// spoilt.) The reduced substep carries over into the next steps and doubles back
    /// towards the planned one after 30 clean steps, so a scene at the edge of
    /// stability runs at the step it can take. [`Cloth::stats`] counts detections and
    /// recoveries. If even the smallest substep fails, the state at the start of the
    /// step is kept and an error is returned.
    pub fn step(&mut self, dt_s: f32, hook: &mut dyn StepHook) -> Result<StepReport, CoarseError> {
        let _span = tracing::trace_span!("coarse_step", n = self.model.n_particles()).entered();
        if !(dt_s.is_finite() && dt_s >= 0.0) {
            return Err(CoarseError::BadParameter { name: "dt_s", value: dt_s, expected: "finite and >= 0" });
        }
        self.stats.steps += 1;
        let (n, h_plan) = self.plan(dt_s);
        let mut report = StepReport { substeps: n, substep_s: h_plan, ..Default::default() };
        let min_scale = 0.5f32.powi(self.params.blowup.max_halvings as i32);
        self.saved.copy_from(&self.state);
        self.saved_contacts.clone_from(&self.contacts);
        let start_time = self.time_s;
        let mut blew_up = false;
        'attempt: loop {
            let n_sub = ((n as f32) / self.dt_scale).round().max(1.0) as u32;
            let h = dt_s / n_sub as f32;
            for _ in 0..n_sub {
                self.stats.substeps += 1;
                if let Err(cause) = self.substep(h, hook) {
                    self.stats.blowups_detected += 1;
                    self.state.copy_from(&self.saved);
                    self.contacts.clone_from(&self.saved_contacts);
                    let failed_at = self.time_s;
                    self.time_s = start_time;
                    if self.dt_scale * 0.5 < min_scale {
                        return Err(CoarseError::Unrecoverable {
                            time_s: failed_at,
                            cause,
                            halvings: self.params.blowup.max_halvings,
                        });
                    }
                    tracing::debug!(time_s = failed_at, %cause, "blow-up; redoing the step with half the substep");
                    self.dt_scale *= 0.5;
                    blew_up = true;
                    continue 'attempt;
                }
            }
            break;
        }
        if blew_up {
            self.stats.recoveries += 1;
            report.recoveries = 1;
            self.clean_steps = 0;
        } else {
            // Double back only after a run of clean steps: doubling at once cycles a
            // scene at the edge of stability through marginally unstable steps that
            // grow too slowly to trip, and its energy creeps up step after step.
            self.clean_steps += 1;
            if self.dt_scale < 1.0 && self.clean_steps >= RECOVERY_HOLD_STEPS {
                self.dt_scale = (self.dt_scale * 2.0).min(1.0);
                self.clean_steps = 0;
            }
        }
        report.max_strain = self.model.strain_stats(&self.state.x).0;
        if report.max_strain > OVERSTRETCHED {
            report.overstretched = self.model.springs_over(&self.state.x, OVERSTRETCHED);
        }
        report.solver_iterations = self.integrator.last_solver_iterations();
        Ok(report)
    }

    /// The current substep scale (1 unless a recent blow-up halved it).
    pub fn dt_scale(&self) -> f32 {
        self.dt_scale
    }

    fn substep(&mut self, h: f32, hook: &mut dyn StepHook) -> Result<(), String> {
        hook.before_substep(self.time_s, h, &mut self.state);
        // Squared lengths: the detector needs a ratio only past its bound (rare).
        self.len2_before.clear();
        for s in self.model.springs.iter().take(self.model.n_structural()) {
            self.len2_before.push((self.state.x[s.j as usize] - self.state.x[s.i as usize]).norm_squared());
        }
        let sys = System {
            model: &self.model,
            gravity: self.params.gravity_m_per_s2,
            wind: self.params.wind_m_per_s,
            friction: self.params.friction,
            contacts: &self.contacts,
        };
        self.integrator.step(&sys, &mut self.state, h);
        if let Some(limit) = self.params.strain_limit {
            self.stats.strain_corrections +=
                limit_strain(&self.model, &mut self.state, limit, None, &mut self.moved_in);
        }
        // Runaway strain is an integrator failure only before collisions move anything:
        // a body that drags cloth along (a kick through a skirt) strains it too, and
        // halving the step would not help that.
        self.check_strain()?;
        self.contacts.clear();
        hook.after_substep(self.time_s + f64::from(h), &mut self.state, &mut self.contacts);
        if let Some(limit) = self.params.strain_limit
            && !self.contacts.is_empty()
        {
            // Collision pushed particles out and may have re-stretched springs; limit
            // again with the touching particles held, so only free cloth gives way.
            self.held.clear();
            self.held.resize(self.state.x.len(), Vec3::zeros());
            for c in &self.contacts {
                self.held[c.particle as usize] = c.normal;
            }
            self.before_limit.clone_from(&self.state.x);
            self.stats.strain_corrections +=
                limit_strain(&self.model, &mut self.state, limit, Some(&self.held), &mut self.moved_in);
            // Its slides and the free ends it hands corrections to do not look at the
            // body: what it moved is collided again. Without this, on CMU 02_01 the
            // blouse ended 27 frames of 180 with a particle more than 2 mm inside that
            // the cache knew was inside (docs/pipeline.md).
            self.moved.clear();
            let (x, before) = (&self.state.x, &self.before_limit);
            self.moved.extend((0..x.len() as u32).filter(|&i| x[i as usize] != before[i as usize]));
            if !self.moved.is_empty() {
                let t = self.time_s + f64::from(h);
                hook.after_limit(t, &mut self.state, &self.before_limit, &self.moved, &mut self.contacts);
            }
        }
        self.check()?;
        self.time_s += f64::from(h);
        Ok(())
    }

    /// The strain part of the blow-up detector: a structural spring beyond
    /// `max_strain` that also grew by more than `max_strain_growth` in this substep's
    /// integration. (Unstable modes grow every substep; cloth a body holds stretched
    /// stays stretched without growing, and is not the integrator's failure.)
    fn check_strain(&self) -> Result<(), String> {
        let lim = &self.params.blowup;
        let bound = 1.0 + lim.max_strain;
        for (s, &before2) in self.model.springs.iter().zip(&self.len2_before) {
            let len2 = (self.state.x[s.j as usize] - self.state.x[s.i as usize]).norm_squared();
            // Under the bound with margin for rounding: neither test below can trip.
            if len2 < (0.999 * bound * s.rest_length_m).powi(2) {
                continue;
            }
            let ratio = len2.sqrt() / s.rest_length_m;
            let before = before2.sqrt() / s.rest_length_m;
            let growing = ratio > bound && ratio - before > lim.max_strain_growth;
            // Beyond twice the bound nothing physical holds a spring: trip regardless.
            if growing || ratio > 1.0 + 2.0 * lim.max_strain {
                return Err(format!(
                    "spring {}–{} is stretched to {ratio:.2}× its rest length (from {before:.2}× one substep before)",
                    s.i, s.j
                ));
            }
        }
        Ok(())
    }

    /// The rest of the blow-up detector: non-finite values and runaway speed.
    fn check(&self) -> Result<(), String> {
        let lim = &self.params.blowup;
        let max_v2 = lim.max_speed_m_per_s * lim.max_speed_m_per_s;
        for (i, (x, v)) in self.state.x.iter().zip(&self.state.v).enumerate() {
            if !(x.iter().all(|c| c.is_finite()) && v.iter().all(|c| c.is_finite())) {
                return Err(format!("particle {i} is not finite"));
            }
            if v.norm_squared() > max_v2 {
                return Err(format!("particle {i} moves at {:.1} m/s", v.norm()));
            }
        }
        Ok(())
    }
}

/// The farthest one correction slides a held particle along its surface (m). Uncapped
/// slides blew up both garments in the CMU 05_06 dance (particles at 40 m/s within
/// 30 frames, where the legs tear the cloth 150% apart); 1 mm per correction (up to
/// 8 mm per substep) keeps the walk's gains and runs the dance through.
const MAX_SLIDE_M: f32 = 0.001;

/// The part of a strain correction `c` a particle touching a surface with outward
/// normal `n` may take (zero normal: a free particle, all of it): all of it when it
/// lifts the particle off or runs along the surface, else only its tangential part, at
/// most [`MAX_SLIDE_M`] (the cloth slides on the body, never into it).
fn held_move(c: Vec3, n: Vec3) -> Vec3 {
    if c.dot(&n) >= 0.0 {
        return c;
    }
    let slide = not_into(c, n);
    let l = slide.norm();
    if l > MAX_SLIDE_M { slide * (MAX_SLIDE_M / l) } else { slide }
}

/// `v` without its part into a surface of outward normal `n` (unchanged when it
/// points out or along, or `n` is zero).
fn not_into(v: Vec3, n: Vec3) -> Vec3 {
    let into = v.dot(&n);
    if into < 0.0 { v - into * n } else { v }
}

/// Provot-style strain limiting over structural springs; returns corrections made.
///
/// `held` gives, per particle, the outward normal of the surface it touches (zero for a
/// free particle). A held end is a one-sided constraint ([`held_move`]): it takes its
/// share of a correction in full where that lifts it off or runs along its surface,
/// and only the tangential part (a slide of at most [`MAX_SLIDE_M`]) where it would
/// push it in; what it cannot take goes to a free other end. So cloth wrapped round a
/// limb (ends on opposite sides, each correction pointing into its surface) slides
/// round it, and cloth bridging a crease (ends on surfaces facing each other, each
/// correction lifting it off) straightens across it. Before, a held end took nothing
/// unless both ends lay on one surface, and those held pairs carried the peak strains:
/// on CMU 02_01 the pants' crotch (a thigh particle and a buttock particle with
/// normals facing, 11.6%, 14 frames over 10% → 10.1%, 1 frame) and the blouse (25.6%,
/// 98 frames → 16.7%, 72, with its whole neckline loop attached as it then was); the
/// run's deepest particle 15.5 → 6.4 mm. Over seven runs with the clip started 0.25 ms
/// apart (`nuno-eval spread`), frames over 10% fell for every garment.
fn limit_strain(
    model: &ClothModel,
    state: &mut State,
    limit: StrainLimit,
    held: Option<&[Vec3]>,
    moved_in: &mut Vec<u32>,
) -> u64 {
    let inv_mass = model.inv_mass();
    let normal_at = |i: usize| held.map_or(Vec3::zeros(), |h| h[i]);
    let mut corrections = 0;
    // The pass each particle last moved in (0: before the first). A spring whose ends
    // have not moved since its check in the pass before is as that check left it, so
    // it is skipped: the same corrections as sweeping every spring every pass.
    moved_in.clear();
    moved_in.resize(state.x.len(), 0);
    for pass in 1..=limit.iterations {
        let mut any = false;
        for s in model.springs.iter().take(model.n_structural()) {
            let (i, j) = (s.i as usize, s.j as usize);
            if pass > 1 && moved_in[i].max(moved_in[j]) + 1 < pass {
                continue;
            }
            let (wi, wj) = (inv_mass[i], inv_mass[j]);
            let w = wi + wj;
            if w == 0.0 {
                continue;
            }
            let d = state.x[j] - state.x[i];
            let max_l = (1.0 + limit.max_strain) * s.rest_length_m;
            // Most springs are within the limit: judged on squared lengths.
            let l2 = d.norm_squared();
            if l2 <= max_l * max_l {
                continue;
            }
            let l = l2.sqrt();
            let dir = d / l;
            let excess = (l - max_l) * dir;
            let (ni, nj) = (normal_at(i), normal_at(j));
            let (mut di, mut dj) = (held_move((wi / w) * excess, ni), held_move(-(wj / w) * excess, nj));
            // What a held end could not take, a free end takes (before held ends took
            // any, the free end took it all).
            let missing = (l - max_l) - (di - dj).dot(&dir);
            if missing > 0.0 {
                if ni == Vec3::zeros() && wi > 0.0 {
                    di += missing * dir;
                } else if nj == Vec3::zeros() && wj > 0.0 {
                    dj -= missing * dir;
                }
            }
            if di == Vec3::zeros() && dj == Vec3::zeros() {
                continue;
            }
            state.x[i] += di;
            state.x[j] += dj;
            moved_in[i] = pass;
            moved_in[j] = pass;
            // Remove the separating relative velocity, so the correction does not undo
            // itself in the next substep (never into a held end's surface).
            let sep = (state.v[j] - state.v[i]).dot(&dir);
            if sep > 0.0 {
                state.v[i] += not_into((wi / w) * sep * dir, ni);
                state.v[j] += not_into(-(wj / w) * sep * dir, nj);
            }
            corrections += 1;
            any = true;
        }
        if !any {
            break;
        }
    }
    corrections
}
