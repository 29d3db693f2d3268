use std::fmt;
use std::time::Instant;

/// A pipeline stage, as timed in [`FrameStats`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Stage {
    /// Sample the clip, pose and skin the body.
    Body,
    /// Update each particle's nearest body vertex.
    Proximity,
    /// Carry particles along with the body (M6).
    Follow,
    /// Integrate the coarse particles, collisions excluded.
    Integrate,
    /// Keep particles out of obstacles or the body (M4), inside the substeps.
    Collide,
    /// Record coordinates relative to the body for the next frame.
    Record,
    /// PN-triangle surface (M7).
    Surface,
    /// Detail penetration avoidance (M8).
    Penetration,
    /// Wrinkle heights (M9–M12).
    Wrinkle,
    /// Shading normals (M13).
    Normals,
    /// Writing output files.
    Export,
}

impl Stage {
    /// Every stage, in pipeline order.
    pub const ALL: [Stage; 11] = [
        Stage::Body,
        Stage::Proximity,
        Stage::Follow,
        Stage::Integrate,
        Stage::Collide,
        Stage::Record,
        Stage::Surface,
        Stage::Penetration,
        Stage::Wrinkle,
        Stage::Normals,
        Stage::Export,
    ];

    /// Short name, also the `stage` field of the tracing span.
    pub fn name(self) -> &'static str {
        match self {
            Stage::Body => "body",
            Stage::Proximity => "proximity",
            Stage::Follow => "follow",
            Stage::Integrate => "integrate",
            Stage::Collide => "collide",
            Stage::Record => "record",
            Stage::Surface => "surface",
            Stage::Penetration => "penetration",
            Stage::Wrinkle => "wrinkle",
            Stage::Normals => "normals",
            Stage::Export => "export",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

/// What one frame cost and did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameStats {
    /// Seconds per stage, indexed by `Stage as usize`.
    pub seconds: [f64; 11],
    /// Coarse substeps taken.
    pub substeps: u32,
    /// Particles found touching an obstacle or the body (summed over substeps).
    pub collisions: u32,
    /// Extra pushes out of the body: a particle whose first push in a collision pass
    /// left it inside (a crease, or a second body part) is pushed again, at most twice
    /// more (summed over particles and substeps).
    pub repushes: u32,
    /// Particles put between two facing body surfaces that no push by the collision
    /// margin clears both of (a cuff between hand and hip, cloth in the armpit),
    /// summed over particles and substeps.
    pub pinches: u32,
    /// Nearest-vertex searches restarted from scratch.
    pub reseeds: u32,
    /// Steps that needed blow-up recovery.
    pub recoveries: u32,
    /// Garments put back on the body in their rest shape after a step that blow-up
    /// recovery could not save ([`crate::BlowUpFallback::Restart`]).
    pub restarts: u32,
    /// Largest coarse strain at the end of the frame.
    pub max_strain: f32,
    /// Coarse springs stretched past [`nuno_coarse::OVERSTRETCHED`] (50%) at the end of
    /// the frame, over all garments: the body is tearing a garment apart (the legs
    /// through a skirt in a dance). Nothing blew up; the cloth is wrong there.
    pub overstretched: u32,
    /// Wall-clock seconds of the whole [`crate::Scene::step`]: about the sum of the
    /// stages when garments are stepped in turn, less with
    /// [`crate::SceneParams::parallel_garments`] (the stages are then CPU time).
    pub wall_s: f64,
}

impl FrameStats {
    /// Adds `other`'s times and counters (a garment's, into the frame's); the strain is
    /// the larger, the wall clock is left as it is.
    pub fn merge(&mut self, other: &FrameStats) {
        for (a, b) in self.seconds.iter_mut().zip(&other.seconds) {
            *a += b;
        }
        self.substeps += other.substeps;
        self.collisions += other.collisions;
        self.repushes += other.repushes;
        self.pinches += other.pinches;
        self.reseeds += other.reseeds;
        self.recoveries += other.recoveries;
        self.restarts += other.restarts;
        self.max_strain = self.max_strain.max(other.max_strain);
        self.overstretched += other.overstretched;
    }

    /// Seconds spent in `stage`.
    pub fn stage_s(&self, stage: Stage) -> f64 {
        self.seconds[stage.index()]
    }

    /// Adds `s` seconds to `stage`.
    pub fn add(&mut self, stage: Stage, s: f64) {
        self.seconds[stage.index()] += s;
    }

    /// Total seconds over all stages.
    pub fn total_s(&self) -> f64 {
        self.seconds.iter().sum()
    }
}

/// Runs `f` as `stage`: inside a `nuno_stage` tracing span, timed into `stats`.
pub fn timed<R>(stats: &mut FrameStats, stage: Stage, f: impl FnOnce() -> R) -> R {
    let _span = tracing::info_span!("nuno_stage", stage = stage.name()).entered();
    let start = Instant::now();
    let r = f();
    stats.add(stage, start.elapsed().as_secs_f64());
    r
}

/// Per-stage totals over many frames; `Display` prints the table like the paper's
/// Table 1 (milliseconds per frame).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct StageTable {
    frames: u64,
    total: [f64; 11],
    max: [f64; 11],
    substeps: u64,
    collisions: u64,
    repushes: u64,
    pinches: u64,
    reseeds: u64,
    recoveries: u64,
    restarts: u64,
    max_strain: f32,
    overstretched_frames: u64,
    wall: f64,
}

impl StageTable {
    /// Adds one frame.
    pub fn push(&mut self, f: &FrameStats) {
        self.frames += 1;
        for k in 0..11 {
            self.total[k] += f.seconds[k];
            self.max[k] = self.max[k].max(f.seconds[k]);
        }
        self.substeps += u64::from(f.substeps);
        self.collisions += u64::from(f.collisions);
        self.repushes += u64::from(f.repushes);
        self.pinches += u64::from(f.pinches);
        self.reseeds += u64::from(f.reseeds);
        self.recoveries += u64::from(f.recoveries);
        self.restarts += u64::from(f.restarts);
        self.max_strain = self.max_strain.max(f.max_strain);
        self.overstretched_frames += u64::from(f.overstretched > 0);
        self.wall += f.wall_s;
    }

    /// Mean wall-clock milliseconds per [`crate::Scene::step`] ([`FrameStats::wall_s`]).
    pub fn mean_wall_ms(&self) -> f64 {
        if self.frames == 0 { 0.0 } else { 1e3 * self.wall / self.frames as f64 }
    }

    /// Frames that ended with a garment overstretched ([`FrameStats::overstretched`]).
    pub fn overstretched_frames(&self) -> u64 {
        self.overstretched_frames
    }

    /// Frames added.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Mean milliseconds per frame of a stage.
    pub fn mean_ms(&self, stage: Stage) -> f64 {
        if self.frames == 0 { 0.0 } else { 1e3 * self.total[stage.index()] / self.frames as f64 }
    }

    /// Mean milliseconds per frame over all stages but export.
    pub fn mean_frame_ms(&self) -> f64 {
        Stage::ALL.iter().filter(|&&s| s != Stage::Export).map(|&s| self.mean_ms(s)).sum()
    }
}

impl fmt::Display for StageTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{:<12} {:>10} {:>10}", "stage", "mean ms", "max ms")?;
        for s in Stage::ALL {
            if self.total[s.index()] > 0.0 {
                writeln!(f, "{:<12} {:>10.3} {:>10.3}", s.name(), self.mean_ms(s), 1e3 * self.max[s.index()])?;
            }
        }
        writeln!(f, "{:<12} {:>10.3}", "frame", self.mean_frame_ms())?;
        if self.wall > 0.0 {
            // The step's wall clock: the stages and what lies between them, or less than
            // their sum with garments stepped in parallel.
            writeln!(f, "{:<12} {:>10.3}", "wall", self.mean_wall_ms())?;
        }
        let per = |x: u64| if self.frames == 0 { 0.0 } else { x as f64 / self.frames as f64 };
        write!(
            f,
            "{} frames; per frame: {:.1} substeps, {:.1} contacts ({:.1} pushed again, {:.1} pinched), {:.2} re-seeds; {} recoveries; max strain {:.1}%",
            self.frames,
            per(self.substeps),
            per(self.collisions),
            per(self.repushes),
            per(self.pinches),
            per(self.reseeds),
            self.recoveries,
            100.0 * self.max_strain
        )?;
        if self.restarts > 0 {
            write!(f, "; {} restarts (a garment put back on the body after a blow-up)", self.restarts)?;
        }
        if self.overstretched_frames > 0 {
            write!(f, "; {} frames with cloth stretched past 50% (torn by the body)", self.overstretched_frames)?;
        }
        Ok(())
    }
}
