//! The motion level composed with the simulator (paper Algorithm 1): a prefix of bends
//! is feasible when the simulator can make each bend *and* some grasp can hold the wire
//! at every placement and move it between them (approach, pulls or pick-and-places, and
//! the final lift out).
//!
//! Completeness (REFERENCE.md §4): a prefix is invalid only when *no* grasp can do it.
//! Grasps are tracked as (grasp, arm posture at the first placement). Each track's legs
//! (the motion into each placement) are planned lazily and cached by (track, prefix), so
//! the first track that works costs one leg per prefix; a track that fails is dropped
//! only for orders through that prefix. Pose-level checks (gripper collision, IK, arm
//! collision) are exact over every track; motion planning is tried for at most
//! `motion_attempts` tracks per prefix, so a prefix whose best tracks all fail to find a
//! path within the RRT budget is reported as blocked with that reason.

use super::Step;
use crate::bend::BendSet;
use crate::geom::Frame;
use crate::grasp::{Grasp, GraspSpec, Tally, Verdict, reason, tally, verdict};
use crate::motion::{
    Hold, Phase, RrtConfig, TransitionFailure, connect, descend, joint_distance, lift_and_descents,
    retreat, transition,
};
use crate::robot::{Cell, Contact, HandE, Joints};
use crate::search::Checker;
use crate::sim::{Direction, Infeasible, MachineStep, Simulator};
use crate::wire::WireState;
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Motion-level settings.
#[derive(Clone, Debug)]
pub struct MotionConfig {
    pub rrt: RrtConfig,
    /// Tracks tried with motion planning per prefix before it is given up.
    pub motion_attempts: usize,
    /// How far the punch backs off from its first contact while the robot moves (rad).
    pub park_clearance: f64,
    /// Grasp positions' spacing along the grip allowance (m) and approach step (rad).
    pub grasp_spacing: f64,
    pub roll_step: f64,
}

/// A grasp held from the first placement on, with the arm posture (IK branch label)
/// taken there.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Track {
    pub grasp: usize,
    pub branch: u8,
}

/// One bend as made: the wire before and after it, where it was placed, the machine.
#[derive(Clone, Debug)]
pub struct Placed {
    pub bend: usize,
    pub direction: Direction,
    pub before: Arc<WireState>,
    pub after: Arc<WireState>,
    /// Wire coordinates → world, throughout the bend.
    pub placement: Frame,
    pub machine: MachineStep,
    /// The cell as the robot meets it moving into this placement (`PlanChecker::cell_for`).
    pub cell: Arc<Cell>,
}

#[derive(Clone, Debug)]
pub struct PlanState {
    pub steps: Vec<Arc<Placed>>,
    /// Tracks not yet shown to fail, most promising first.
    tracks: Arc<Vec<Track>>,
}

impl PlanState {
    pub fn wire(&self) -> Option<&WireState> {
        self.steps.last().map(|p| p.after.as_ref())
    }
}

/// The robot's motion into a placement (or out after the last bend).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LegKind {
    /// Straight down into the first placement.
    Approach,
    /// Feed through the rollers, then twist.
    Pull,
    /// Lift out, transit, place down.
    PickAndPlace,
    /// Straight up out of the rollers after the last bend.
    Retreat,
}

#[derive(Clone, Debug)]
pub struct Leg {
    pub kind: LegKind,
    pub path: Vec<Joints>,
    /// A pick-and-place whose transit is not planned yet: it goes between
    /// `path[i - 1]` (the lift's top) and `path[i]` (the chosen descent's top).
    pub pending_transit: Option<usize>,
    /// A pick-and-place's lift top (index into `path`): from there the wire is out of
    /// the machine and the punch may move to the next bend's start.
    pub lift_top: Option<usize>,
}

/// Why a track cannot make a leg.
#[derive(Clone, Debug, PartialEq)]
pub enum LegFailure {
    GripperCollides(Contact),
    NoIk,
    ArmCollides(Contact),
    /// The first placement is reachable, but not collision-free in the track's posture.
    PostureUnavailable,
    Motion(TransitionFailure),
}

/// Why a prefix is blocked.
#[derive(Clone, Debug, PartialEq)]
pub enum Blocked {
    /// The simulator cannot make the bend (in either direction).
    Bend(Infeasible),
    /// No grasp can take the wire at the placement: counts over all grasps.
    NoGrasp(Tally),
    /// Grasps exist at the placement but the robot cannot move the wire there (the
    /// most promising track's failure, at the leg where it failed).
    Motion {
        track: Track,
        leg: usize,
        failure: TransitionFailure,
    },
}

impl std::fmt::Display for Blocked {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Blocked::Bend(r) => write!(f, "{r}"),
            Blocked::NoGrasp(t) => write!(
                f,
                "no grasp holds the wire at this placement ({} gripper collisions, {} without IK, {} with every arm posture colliding)",
                t.gripper_collides, t.no_ik, t.arm_collides
            ),
            Blocked::Motion {
                track,
                leg,
                failure,
            } => write!(
                f,
                "the robot cannot move the wire into placement {} with grasp {} (posture {}): {} failed, {}",
                leg + 1,
                track.grasp,
                track.branch,
                phase_name(failure.phase),
                failure.why
            ),
        }
    }
}

pub fn phase_name(p: Phase) -> &'static str {
    match p {
        Phase::Pull => "pull",
        Phase::Lift => "lift",
        Phase::Transit => "transit",
        Phase::Place => "place",
    }
}

type LegKey = (Track, Vec<(usize, Direction)>, bool);

/// The bends (with directions) of `steps[..=j]`: what a leg's or pose's result depends on.
fn prefix_key(steps: &[Arc<Placed>], j: usize) -> Vec<(usize, Direction)> {
    steps[..=j].iter().map(|p| (p.bend, p.direction)).collect()
}
type LegResult = Result<Arc<Leg>, LegFailure>;
/// A track's legs, or the failing leg's index and why.
type Verified = Result<Vec<Arc<Leg>>, (usize, LegFailure)>;
type PoseKey = (usize, Vec<(usize, Direction)>);

/// Drop the cache when it grows past this many legs (long searches).
const CACHE_LIMIT: usize = 200_000;

pub struct PlanChecker<'a> {
    pub sim: &'a Simulator,
    pub set: &'a BendSet,
    pub cell: &'a Cell,
    pub gripper: &'a HandE,
    pub grasps: Vec<Grasp>,
    pub config: MotionConfig,
    cumulative: Vec<f64>,
    tracks: Arc<Vec<Track>>,
    cache: Mutex<HashMap<LegKey, LegResult>>,
    poses: Mutex<HashMap<PoseKey, Verdict>>,
}

impl<'a> PlanChecker<'a> {
    /// Ranks the tracks by how many first placements (each bend made first, in either
    /// direction) they can take: a track that no first placement admits is left out,
    /// since every order starts with one of those placements.
    pub fn new(
        sim: &'a Simulator,
        set: &'a BendSet,
        cell: &'a Cell,
        gripper: &'a HandE,
        config: MotionConfig,
    ) -> Self {
        let grasps =
            GraspSpec::along(set.grip_allowance, config.grasp_spacing, config.roll_step).grasps();
        let cumulative = set.cumulative_rotations();
        let straight = WireState::straight(set);
        let mut score: HashMap<Track, usize> = HashMap::new();
        for (i, cum) in cumulative.iter().enumerate() {
            for d in Direction::BOTH {
                let Ok(o) = sim.apply(&straight, set, i, *cum, d) else {
                    continue;
                };
                let placement = cell.machine_pose.then(&o.placement);
                for (g, v) in reason(cell, gripper, &straight, &placement, &grasps)
                    .into_iter()
                    .enumerate()
                {
                    if let Verdict::Feasible(branches) = v {
                        for (label, _) in branches {
                            *score
                                .entry(Track {
                                    grasp: g,
                                    branch: label,
                                })
                                .or_default() += 1;
                        }
                    }
                }
            }
        }
        let mut tracks: Vec<(Track, usize)> = score.into_iter().collect();
        tracks.sort_by(|a, b| {
            b.1.cmp(&a.1)
                .then(a.0.grasp.cmp(&b.0.grasp))
                .then(a.0.branch.cmp(&b.0.branch))
        });
        PlanChecker {
            sim,
            set,
            cell,
            gripper,
            grasps,
            config,
            cumulative,
            tracks: Arc::new(tracks.into_iter().map(|(t, _)| t).collect()),
            cache: Mutex::new(HashMap::new()),
            poses: Mutex::new(HashMap::new()),
        }
    }

    pub fn track_count(&self) -> usize {
        self.tracks.len()
    }

    fn hold<'w>(&self, track: Track, wire: &'w WireState) -> Hold<'w> {
        let g = self.grasps[track.grasp];
        Hold {
            grasp: track.grasp,
            segments: &wire.segments,
            radius: wire.diameter / 2.0,
            tcp_in_wire: g.tcp_in_wire(wire),
            grip_s: g.s,
        }
    }

    /// The cell as the robot meets it moving into a placement whose bend starts from
    /// `ready`. Before the first placement the punch has moved from its zero to there
    /// while the wire was out; later, it moves there from `parked` (where it waited
    /// after the previous bend) during the leg, so both positions are obstacles.
    fn cell_for(&self, parked: Option<f64>, ready: f64) -> Cell {
        match parked {
            None => self.cell.with_punch_at(ready),
            Some(parked) => self.cell.with_punches_at(&[parked, ready]),
        }
    }

    /// The seeded RRT-Connect settings of leg `j`.
    fn leg_rrt(&self, j: usize) -> RrtConfig {
        RrtConfig {
            seed: self.config.rrt.seed.wrapping_add(j as u64),
            ..self.config.rrt.clone()
        }
    }

    fn compute_leg(
        &self,
        track: Track,
        steps: &[Arc<Placed>],
        j: usize,
        start: Option<&Joints>,
        is_retreat: bool,
    ) -> LegResult {
        let rrt = self.leg_rrt(j);
        if is_retreat {
            let last = &steps[j];
            let cell = self
                .cell
                .with_punch_at(last.machine.park_angle(self.config.park_clearance));
            let hold = self.hold(track, &last.after);
            let q = start.expect("a retreat follows a leg");
            let path = retreat(&cell, self.gripper, &hold, q, &last.placement)
                .map_err(LegFailure::Motion)?;
            return Ok(Arc::new(Leg {
                kind: LegKind::Retreat,
                path,
                pending_transit: None,
                lift_top: None,
            }));
        }
        // `pose` has already checked the gripper, IK and the arm at this placement.
        let placed = &steps[j];
        let cell = &steps[j].cell;
        let hold = self.hold(track, &placed.before);
        let tcp = placed.placement.then(&hold.tcp_in_wire);
        let Some(start) = start else {
            let Some((_, q)) = cell
                .ik_tcp_labelled(&tcp)
                .into_iter()
                .find(|(label, _)| *label == track.branch)
            else {
                return Err(LegFailure::NoIk);
            };
            let path = descend(cell, self.gripper, &hold, &q, &placed.placement)
                .map_err(LegFailure::Motion)?;
            return Ok(Arc::new(Leg {
                kind: LegKind::Approach,
                path,
                pending_transit: None,
                lift_top: None,
            }));
        };
        let from = &steps[j - 1].placement;
        let pull = steps[..j].iter().all(|p| placed.bend < p.bend);
        let hold_prev = self.hold(track, &steps[j - 1].after);
        let mut failure = None;
        // In a pull the wire stays in the rollers, so the punch turns from where it
        // parked to the next start with the wire there.
        let parked = steps[j - 1].machine.park_angle(self.config.park_clearance);
        let in_bender = self.cell.machine_pose.inverse().then(&placed.placement);
        let punch_clear = pull
            && self
                .sim
                .punch_path_clear(
                    &placed.before,
                    &in_bender,
                    parked,
                    placed.machine.punch_start,
                )
                .is_ok();
        if pull && !punch_clear {
            failure = Some(TransitionFailure {
                grasp: track.grasp,
                phase: Phase::Pull,
                why: format!(
                    "after pulling, the punch cannot turn from {:.1}° to its start {:.1}° past the wire",
                    parked.to_degrees(),
                    placed.machine.punch_start.to_degrees()
                ),
            });
        }
        if punch_clear {
            match transition(
                cell,
                self.gripper,
                &hold_prev,
                start,
                from,
                &placed.placement,
                true,
                &rrt,
            ) {
                Ok(path) => {
                    return Ok(Arc::new(Leg {
                        kind: LegKind::Pull,
                        path,
                        pending_transit: None,
                        lift_top: None,
                    }));
                }
                Err(f) => failure = Some(f),
            }
        }
        // Pick-and-place, lazily: the straight lift and descent now (cheap, and they
        // fix where the arm ends up); the transit between them only once a whole order
        // is found (`complete_transits`), as in lazy collision checking.
        match lift_and_descents(
            cell,
            self.gripper,
            &hold_prev,
            start,
            from,
            &placed.placement,
            true,
        ) {
            Ok((lift, descents)) => {
                let top = *lift.last().expect("a move has samples");
                let down = descents
                    .into_iter()
                    .min_by(|a, b| {
                        joint_distance(&a[0], &top).total_cmp(&joint_distance(&b[0], &top))
                    })
                    .expect("at least one descent");
                let at = lift.len();
                let mut path = lift;
                path.extend(down);
                Ok(Arc::new(Leg {
                    kind: LegKind::PickAndPlace,
                    path,
                    pending_transit: Some(at),
                    lift_top: Some(at - 1),
                }))
            }
            Err(f) => Err(LegFailure::Motion(failure.unwrap_or(f))),
        }
    }

    /// Plans the transits left pending along `state`'s first tracks, replacing each
    /// cached leg by its full path or by its failure. The first track whose every leg
    /// is complete, or `None` when the first `motion_attempts` tracks with pending
    /// transits all fail (the search then runs again and, seeing those failures in the
    /// cache, finds other orders or tracks).
    pub fn complete_transits(&self, state: &PlanState) -> Option<(Track, Vec<Arc<Leg>>)> {
        let mut attempts = 0;
        for &track in state.tracks.iter() {
            if attempts >= self.config.motion_attempts {
                return None;
            }
            let Ok(legs) = self.verify(track, &state.steps) else {
                continue;
            };
            if legs.iter().all(|l| l.pending_transit.is_none()) {
                return Some((track, legs));
            }
            attempts += 1;
            let mut ok = true;
            for (j, leg) in legs.iter().enumerate() {
                let Some(at) = leg.pending_transit else {
                    continue;
                };
                let cell = &state.steps[j].cell;
                let hold = self.hold(track, &state.steps[j - 1].after);
                let rrt = self.leg_rrt(j);
                let lift = leg.path[..at].to_vec();
                let down = leg.path[at..].to_vec();
                let result = connect(cell, self.gripper, &hold, lift, vec![down], &rrt)
                    .map(|path| {
                        Arc::new(Leg {
                            kind: LegKind::PickAndPlace,
                            path,
                            pending_transit: None,
                            lift_top: Some(at - 1),
                        })
                    })
                    .map_err(LegFailure::Motion);
                ok &= result.is_ok();
                let key: LegKey = (track, prefix_key(&state.steps, j), false);
                self.cache.lock().expect("cache lock").insert(key, result);
                if !ok {
                    break;
                }
            }
            if ok {
                let Ok(legs) = self.verify(track, &state.steps) else {
                    continue;
                };
                return Some((track, legs));
            }
        }
        None
    }

    fn leg(
        &self,
        track: Track,
        steps: &[Arc<Placed>],
        j: usize,
        start: Option<&Joints>,
        is_retreat: bool,
    ) -> LegResult {
        let key: LegKey = (track, prefix_key(steps, j), is_retreat);
        if let Some(r) = self.cache.lock().expect("cache lock").get(&key) {
            return r.clone();
        }
        let t0 = std::time::Instant::now();
        let r = self.compute_leg(track, steps, j, start, is_retreat);
        if std::env::var_os("WIREBEND_TRACE").is_some() {
            eprintln!(
                "leg {j} track {track:?} retreat {is_retreat}: {:.1} ms {:?}",
                t0.elapsed().as_secs_f64() * 1e3,
                r.as_ref()
                    .map(|l| l.kind)
                    .map_err(|e| format!("{e:?}").chars().take(150).collect::<String>())
            );
        }
        let mut cache = self.cache.lock().expect("cache lock");
        if cache.len() >= CACHE_LIMIT {
            cache.clear();
        }
        cache.insert(key, r.clone());
        r
    }

    /// Whether the grasp can be taken at placement `j` at all: the gripper alone is
    /// free, and some arm posture (for the first placement, the track's own) reaches it
    /// without collision. Cheap, cached per grasp and prefix, and checked for every
    /// placement before any motion is planned (the paper's common-grasp filter).
    fn pose(&self, track: Track, steps: &[Arc<Placed>], j: usize) -> Result<(), LegFailure> {
        let key: PoseKey = (track.grasp, prefix_key(steps, j));
        let cached = self.poses.lock().expect("pose cache").get(&key).cloned();
        let v = cached.unwrap_or_else(|| {
            let placed = &steps[j];
            let v = verdict(
                &placed.cell,
                self.gripper,
                &placed.before,
                &placed.placement,
                &self.grasps[track.grasp],
            );
            let mut cache = self.poses.lock().expect("pose cache");
            if cache.len() >= CACHE_LIMIT {
                cache.clear();
            }
            cache.insert(key, v.clone());
            v
        });
        match v {
            Verdict::Feasible(branches) => {
                if j > 0 || branches.iter().any(|(label, _)| *label == track.branch) {
                    Ok(())
                } else {
                    Err(LegFailure::PostureUnavailable)
                }
            }
            Verdict::GripperCollides(c) => Err(LegFailure::GripperCollides(c)),
            Verdict::NoIk => Err(LegFailure::NoIk),
            Verdict::ArmCollides(c) => Err(LegFailure::ArmCollides(c)),
        }
    }

    /// Every leg of `track` through `steps` (and the retreat when the order is
    /// complete), or the index of the failing leg and why.
    fn verify(&self, track: Track, steps: &[Arc<Placed>]) -> Verified {
        for j in 0..steps.len() {
            if let Err(f) = self.pose(track, steps, j) {
                return Err((j, f));
            }
        }
        let mut legs: Vec<Arc<Leg>> = Vec::with_capacity(steps.len() + 1);
        let complete = steps.len() == self.set.bends.len();
        let count = steps.len() + usize::from(complete);
        for k in 0..count {
            let is_retreat = k == steps.len();
            let j = if is_retreat { k - 1 } else { k };
            let start = legs
                .last()
                .map(|l| *l.path.last().expect("legs have samples"));
            match self.leg(track, steps, j, start.as_ref(), is_retreat) {
                Ok(leg) => legs.push(leg),
                Err(f) => return Err((j, f)),
            }
        }
        Ok(legs)
    }

    fn motion_level(
        &self,
        state: &PlanState,
        steps: Vec<Arc<Placed>>,
    ) -> Result<PlanState, Blocked> {
        let j = steps.len() - 1;
        let mut alive = Vec::with_capacity(state.tracks.len());
        let mut attempts = 0;
        let mut best: Option<(usize, Track, TransitionFailure)> = None;
        let mut found = false;
        for &t in state.tracks.iter() {
            if found || attempts >= self.config.motion_attempts {
                // Not shown to fail: kept for other orders through this prefix.
                alive.push(t);
                continue;
            }
            match self.verify(t, &steps) {
                Ok(_) => {
                    found = true;
                    alive.push(t);
                }
                Err((leg, f)) => {
                    // Counted whether planned now or found in the cache, so the
                    // answer for a prefix does not depend on what was planned before.
                    if matches!(f, LegFailure::Motion(_)) {
                        attempts += 1;
                    }
                    if let LegFailure::Motion(m) = f
                        && best.as_ref().is_none_or(|(l, _, _)| leg > *l)
                    {
                        best = Some((leg, t, m));
                    }
                }
            }
        }
        if found {
            return Ok(PlanState {
                steps,
                tracks: Arc::new(alive),
            });
        }
        if let Some((leg, track, failure)) = best {
            return Err(Blocked::Motion {
                track,
                leg,
                failure,
            });
        }
        let placed = &steps[j];
        let cell = &steps[j].cell;
        let verdicts = reason(
            cell,
            self.gripper,
            &placed.before,
            &placed.placement,
            &self.grasps,
        );
        Err(Blocked::NoGrasp(tally(&verdicts)))
    }
}

impl Checker for PlanChecker<'_> {
    type State = PlanState;
    type Reason = Blocked;
    type Choice = Step;

    fn bend_count(&self) -> usize {
        self.set.bends.len()
    }

    fn initial(&self) -> PlanState {
        PlanState {
            steps: Vec::new(),
            tracks: self.tracks.clone(),
        }
    }

    fn check(&self, state: &PlanState, bend: usize) -> Result<(PlanState, Step), Blocked> {
        let straight;
        let wire = match state.wire() {
            Some(w) => w,
            None => {
                straight = WireState::straight(self.set);
                &straight
            }
        };
        let before = state
            .steps
            .last()
            .map(|p| p.after.clone())
            .unwrap_or_else(|| Arc::new(wire.clone()));
        let mut first_bend_failure = None;
        let mut first_motion_failure = None;
        for d in Direction::BOTH {
            let o = match self
                .sim
                .apply(wire, self.set, bend, self.cumulative[bend], d)
            {
                Ok(o) => o,
                Err(r) => {
                    first_bend_failure.get_or_insert(r);
                    continue;
                }
            };
            let step = Step {
                direction: d,
                punch_travel: (o.machine.punch_end - o.machine.punch_start).abs(),
            };
            let mut steps = state.steps.clone();
            let clearance = self.config.park_clearance;
            let parked = state.steps.last().map(|p| p.machine.park_angle(clearance));
            let cell = Arc::new(self.cell_for(parked, o.machine.park_angle(clearance)));
            steps.push(Arc::new(Placed {
                bend,
                direction: d,
                before: before.clone(),
                after: Arc::new(o.state),
                placement: self.cell.machine_pose.then(&o.placement),
                machine: o.machine,
                cell,
            }));
            match self.motion_level(state, steps) {
                Ok(next) => return Ok((next, step)),
                Err(b) => {
                    first_motion_failure.get_or_insert(b);
                }
            }
        }
        Err(first_motion_failure
            .or(first_bend_failure.map(Blocked::Bend))
            .expect("some direction was tried"))
    }

    fn reason_kind(reason: &Blocked) -> &'static str {
        match reason {
            Blocked::Bend(r) => r.kind(),
            Blocked::NoGrasp(_) => "no grasp at the placement",
            Blocked::Motion { failure, .. } => match failure.phase {
                Phase::Pull => "pull blocked",
                Phase::Lift => "lift blocked",
                Phase::Transit => "transit blocked",
                Phase::Place => "place blocked",
            },
        }
    }

    fn future_depends_on_set_only(&self) -> bool {
        // Which grasps survive, and the arm's posture, depend on the order.
        false
    }

    fn reason_depends_on_set_only(&self, reason: &Blocked) -> bool {
        // The simulator's verdict depends only on the wire's shape, which depends only on
        // the bends done; the punch's way after a pull is part of the motion level.
        matches!(reason, Blocked::Bend(_))
    }
}
