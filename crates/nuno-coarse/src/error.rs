/// Errors of the coarse dynamics.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CoarseError {
    /// The garment mesh is invalid.
    #[error("garment mesh: {0}")]
    Mesh(#[from] nuno_mesh::MeshError),
    /// A parameter is out of its physical range.
    #[error("parameter {name} = {value} is out of range: {expected}")]
    BadParameter {
        /// Field name.
        name: &'static str,
        /// The value given.
        value: f32,
        /// What is allowed.
        expected: &'static str,
    },
    /// A particle index is out of range.
    #[error("particle {index} does not exist (the cloth has {n_particles})")]
    NoSuchParticle {
        /// The index given.
        index: usize,
        /// How many particles there are.
        n_particles: usize,
    },
    /// A per-particle array has the wrong length.
    #[error("{what} has {len} entries for {n_particles} particles")]
    WrongLength {
        /// What was given.
        what: &'static str,
        /// Its length.
        len: usize,
        /// How many particles there are.
        n_particles: usize,
    },
    /// Two particles cannot be tied (the same particle, or coincident at rest).
    #[error("particles {a} and {b} cannot be tied: {reason}")]
    BadTie {
        /// First particle.
        a: u32,
        /// Second particle.
        b: u32,
        /// Why.
        reason: &'static str,
    },
    /// The simulation blew up and halving the step did not help.
    #[error(
        "simulation blew up at t = {time_s:.4} s ({cause}) even after halving the step {halvings} times; \
         lower the stiffness, raise the substeps or use the implicit integrator"
    )]
    Unrecoverable {
        /// Simulated time of the failing substep.
        time_s: f64,
        /// What tripped the detector.
        cause: String,
        /// How many halvings were tried.
        halvings: u32,
    },
}
