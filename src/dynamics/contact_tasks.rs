//! Every contact of one evaluation of the right-hand side as tasks: the land's (task 0) and
//! each ball's race and pocket contacts (task `j + 1` for ball `j`); and likewise the
//! forward differences of the linearly implicit method's `W` (each ball's part, the cage's
//! block). They are independent of each other, so the thread evaluating the equations and, for a fast loop that
//! runs alone, one helper thread ([`ContactTasks::serve`], [`Helper`]) take them in turn; each
//! result is the same bits whichever thread computes it, and the right-hand side reads them in
//! ball order.
//!
//! **Why a helper of our own, spinning, and not rayon's `join`.** A right-hand side takes
//! 40 to 250 us and the integrator's own work between two of them a few microseconds. Rayon's
//! idle threads go to sleep within some tens of microseconds, and on this machine (a KVM
//! guest) waking one costs about as much as the work it would take: measured, the fast loop
//! with its contacts under `rayon::join` spent 13 % of its time in the kernel's wake-up path
//! and its second thread did a seventh of the contacts. The helper instead spins between
//! evaluations ([`SPINS`] rounds, about 56 us here, then [`YIELDS`] rounds of yielding the
//! processor, then parked until the next is posted), so a posted evaluation is taken up
//! within a spin round while the loop runs. On a machine whose cores are busy with other work
//! the helper yields to it, and the evaluating thread, waiting for a helper's task, yields too
//! after [`SPINS`] rounds (a helper preempted mid-task would otherwise cost it a time slice
//! of spinning); there the helper gains little, and `dynamics::set_threads(1)` keeps the loop
//! on its one thread.
//!
//! **The protocol.** One atomic word holds the evaluation's number (high 32 bits) and the
//! next task to take (low 32); a thread takes a task by incrementing it (compare-and-swap, so a
//! stale number never takes a task of the next evaluation), computes it into the task's slot
//! (a mutex each, uncontended), and counts it done. The evaluating thread posts, takes tasks
//! itself until none is left, and waits for the count: at most the helper's last task.

use super::equations::{
    BallContacts, BallJacobian, Motions, Params, RhsError, assemble, ball_contacts, ball_jacobian,
    cage_land_jacobian, land_contact, ring_moves,
};
use super::integrator::Jacobian;
use super::state::{Ball, BallCoordinates, Cage, State};
use crate::geometry::queries::WallMemory;
use crate::interfaces::cage_land::LandOutput;
use crate::interfaces::motion::RaceMotion;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, RwLock};

/// Rounds a waiting thread spins (`spin_loop` and two atomic loads: 28 ns a round measured
/// here, 56 us in all) before it yields.
const SPINS: u32 = 2_000;
/// Rounds the idle helper then yields the processor (1.2 us a round measured here with other
/// threads runnable, about 2.3 ms in all) before it parks.
const YIELDS: u32 = 2_000;

/// What the tasks compute: the contacts, or `W`'s parts.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Work {
    Contacts,
    Jacobian,
}

/// What the tasks read: the instant's time, the balls' states, the rings' and cage's motions;
/// for `W`, the coordinates, each ball's stiff components, the ring's moved motions and the
/// cage.
#[derive(Debug, Clone)]
struct Input {
    work: Work,
    time: f64,
    balls: Vec<Ball>,
    motions: Option<Motions>,
    coordinates: BallCoordinates,
    stiff: Vec<[f64; 9]>,
    ring_moves: Vec<(RaceMotion, f64)>,
    cage: Option<Cage>,
}

impl Input {
    /// The work at `state` (its time and balls) and `motions`.
    fn set(&mut self, work: Work, state: &State, motions: &Motions) {
        self.work = work;
        self.time = state.time;
        self.balls.clear();
        self.balls.extend_from_slice(&state.balls);
        self.motions = Some(*motions);
    }
}

/// A ball's task's slot: its contacts, its pocket query's memory, its failure; its part of
/// `W`.
#[derive(Debug, Default)]
struct BallSlot {
    contacts: BallContacts,
    memory: WallMemory,
    error: Option<RhsError>,
    jacobian: BallJacobian,
}

/// The land's task's slot: its output and its touching faces `(face, pressure Pa, sliding
/// speed m/s)`; the cage's block of `W`.
#[derive(Debug)]
struct LandSlot {
    land: LandOutput,
    faces: Vec<(u32, f64, f64)>,
    cage_block: [f64; 81],
}

impl Default for LandSlot {
    fn default() -> Self {
        Self {
            land: LandOutput::default(),
            faces: Vec::new(),
            cage_block: [0.0; 81],
        }
    }
}

/// The tasks of one evaluation at a time, and their results.
#[derive(Debug)]
pub(super) struct ContactTasks {
    input: RwLock<Input>,
    balls: Vec<Mutex<BallSlot>>,
    land: Mutex<LandSlot>,
    /// The evaluation's number (high 32 bits) and the next task to take (low 32).
    claim: AtomicU64,
    /// Tasks of the current evaluation done.
    completed: AtomicU32,
    /// The number of the last evaluation posted (the evaluating thread's only).
    posted: AtomicU32,
    stop: AtomicBool,
    parked: AtomicBool,
    /// A panic of the helper in a task, handed to the evaluating thread.
    panic: Mutex<Option<Box<dyn std::any::Any + Send>>>,
}

impl ContactTasks {
    pub(super) fn new(ball_count: usize) -> Self {
        Self {
            input: RwLock::new(Input {
                work: Work::Contacts,
                time: 0.0,
                balls: Vec::new(),
                motions: None,
                coordinates: BallCoordinates::Cartesian,
                stiff: Vec::new(),
                ring_moves: Vec::new(),
                cage: None,
            }),
            balls: (0..ball_count).map(|_| Mutex::default()).collect(),
            land: Mutex::default(),
            // Nothing to take before the first evaluation.
            claim: AtomicU64::new(u32::MAX as u64),
            completed: AtomicU32::new(0),
            posted: AtomicU32::new(0),
            stop: AtomicBool::new(false),
            parked: AtomicBool::new(false),
            panic: Mutex::new(None),
        }
    }

    fn count(&self) -> u32 {
        self.balls.len() as u32 + 1
    }

    /// Evaluates every task at `state` (its time and balls) and `motions`, with the helper's help when there is
    /// one, and hands the results over: each ball's contacts into `contacts`, the land's
    /// touching faces into `faces`; returns the land's output, or the failure of the
    /// lowest-numbered failing ball. `alongside` runs on this thread once the tasks are
    /// posted, before it takes its own share of them.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn evaluate(
        &self,
        p: &Params,
        state: &State,
        motions: &Motions,
        helper: Option<&Helper>,
        contacts: &mut [BallContacts],
        faces: &mut Vec<(u32, f64, f64)>,
        alongside: &mut dyn FnMut(),
    ) -> Result<LandOutput, RhsError> {
        lock_write(&self.input).set(Work::Contacts, state, motions);
        self.dispatch(p, helper, alongside);
        for (out, slot) in contacts.iter_mut().zip(&self.balls) {
            let slot = lock(slot);
            if let Some(e) = &slot.error {
                return Err(e.clone());
            }
            *out = slot.contacts;
        }
        // The slot's faces handed over whole (its task clears what it gets back).
        let mut land = lock(&self.land);
        std::mem::swap(faces, &mut land.faces);
        Ok(land.land)
    }

    /// `W`'s forward differences at `state` and `motions` (`stiff`: each ball's stiff
    /// components in the flat vector's `coordinates`), with the helper's help when there is
    /// one, assembled into `w` ([`assemble`]).
    #[allow(clippy::too_many_arguments)]
    pub(super) fn jacobian(
        &self,
        p: &Params,
        coordinates: BallCoordinates,
        state: &State,
        motions: &Motions,
        stiff: &[[f64; 9]],
        helper: Option<&Helper>,
        w: &mut Jacobian,
    ) {
        {
            let mut input = lock_write(&self.input);
            input.set(Work::Jacobian, state, motions);
            input.coordinates = coordinates;
            input.stiff.clear();
            input.stiff.extend_from_slice(stiff);
            input.ring_moves = ring_moves(p, &state.inner_ring);
            input.cage = Some(state.cage.clone());
        }
        self.dispatch(p, helper, &mut || {});
        let balls = self.balls.iter().map(|slot| lock(slot).jacobian);
        assemble(p, balls, &lock(&self.land).cage_block, w);
    }

    /// Runs every task of the input just written: on this thread alone, or posted, taken in
    /// turn with the helper, and waited for; and `alongside` on this thread, first or (with
    /// the helper) once the tasks are posted.
    fn dispatch(&self, p: &Params, helper: Option<&Helper>, alongside: &mut dyn FnMut()) {
        let Some(helper) = helper else {
            alongside();
            (0..self.count()).for_each(|i| self.run(p, i));
            return;
        };
        let number = self.posted.load(Ordering::Relaxed).wrapping_add(1);
        self.posted.store(number, Ordering::Relaxed);
        self.completed.store(0, Ordering::Relaxed);
        self.claim.store((number as u64) << 32, Ordering::SeqCst);
        if self.parked.load(Ordering::SeqCst) {
            helper.thread.unpark();
        }
        alongside();
        self.take(p, number);
        let mut waited = 0u32;
        while self.completed.load(Ordering::Acquire) < self.count() {
            waited = waited.saturating_add(1);
            if waited < SPINS {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
        if let Some(payload) = lock(&self.panic).take() {
            std::panic::resume_unwind(payload);
        }
    }

    /// Takes the tasks of evaluation `number` until none is left.
    fn take(&self, p: &Params, number: u32) {
        let count = self.count() as u64;
        let mut claim = self.claim.load(Ordering::Acquire);
        while claim >> 32 == number as u64 && claim & 0xffff_ffff < count {
            match self.claim.compare_exchange_weak(
                claim,
                claim + 1,
                Ordering::AcqRel,
                Ordering::Acquire,
            ) {
                Ok(_) => {
                    let task = (claim & 0xffff_ffff) as u32;
                    if let Err(payload) =
                        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| self.run(p, task)))
                    {
                        *lock(&self.panic) = Some(payload);
                    }
                    self.completed.fetch_add(1, Ordering::Release);
                    claim = self.claim.load(Ordering::Acquire);
                }
                Err(now) => claim = now,
            }
        }
    }

    /// Task `i` of the input's work: first (0) the land's contact or the cage's block, the
    /// longest (the land's faces; nine land contacts for the block), so that the thread that
    /// takes it is not the one the other waits for at the end; then ball `i - 1`'s contacts or
    /// part of `W`.
    fn run(&self, p: &Params, i: u32) {
        let input = lock_read(&self.input);
        let motions = input.motions.as_ref().expect("posted with its motions");
        let j = (i as usize).wrapping_sub(1);
        match (self.balls.get(j), input.work) {
            (Some(slot), Work::Contacts) => {
                let mut slot = lock(slot);
                let BallSlot {
                    contacts,
                    memory,
                    error,
                    ..
                } = &mut *slot;
                *error =
                    ball_contacts(p, input.time, j, &input.balls[j], motions, memory, contacts)
                        .err();
            }
            (Some(slot), Work::Jacobian) => ball_jacobian(
                p,
                input.coordinates,
                &input.stiff[j],
                &input.balls[j],
                motions,
                &input.ring_moves,
                &mut lock(slot).jacobian,
            ),
            (None, Work::Contacts) => {
                let mut slot = lock(&self.land);
                let LandSlot { land, faces, .. } = &mut *slot;
                faces.clear();
                *land = land_contact(
                    p,
                    &motions.cage,
                    &motions.guide_race,
                    |i, pressure, speed| faces.push((i as u32, pressure, speed)),
                );
            }
            (None, Work::Jacobian) => {
                let cage = input.cage.as_ref().expect("posted with the cage");
                cage_land_jacobian(p, cage, motions, &mut lock(&self.land).cage_block);
            }
        }
    }

    /// The helper's loop: takes the tasks of each evaluation posted until stopped, spinning,
    /// then yielding, then parked in between.
    pub(super) fn serve(&self, p: &Params) {
        let mut idle = 0u32;
        loop {
            if self.stop.load(Ordering::Acquire) {
                return;
            }
            let claim = self.claim.load(Ordering::Acquire);
            if claim & 0xffff_ffff < self.count() as u64 {
                self.take(p, (claim >> 32) as u32);
                idle = 0;
                continue;
            }
            idle = idle.saturating_add(1);
            if idle < SPINS {
                std::hint::spin_loop();
            } else if idle < SPINS + YIELDS {
                std::thread::yield_now();
            } else {
                // Announce the park, then look once more: the evaluating thread either sees
                // `parked` and unparks, or posted before and is seen here.
                self.parked.store(true, Ordering::SeqCst);
                let claim = self.claim.load(Ordering::SeqCst);
                if claim & 0xffff_ffff >= self.count() as u64 && !self.stop.load(Ordering::SeqCst) {
                    std::thread::park();
                }
                self.parked.store(false, Ordering::SeqCst);
                idle = 0;
            }
        }
    }
}

/// The helper thread of a [`ContactTasks`]: stopped (and so joinable by its scope) when this
/// is dropped, however the loop that used it ended.
#[derive(Debug)]
pub(super) struct Helper {
    tasks: Arc<ContactTasks>,
    thread: std::thread::Thread,
}

impl Helper {
    /// Spawns the helper of `tasks` in `scope`; none when the system gives no thread (the
    /// loop then evaluates every task itself).
    pub(super) fn spawn<'scope, 'env>(
        scope: &'scope std::thread::Scope<'scope, 'env>,
        tasks: Arc<ContactTasks>,
        p: &'env Params,
    ) -> Option<Self> {
        let served = Arc::clone(&tasks);
        let handle = std::thread::Builder::new()
            .name("fast-loop-helper".into())
            .spawn_scoped(scope, move || served.serve(p))
            .ok()?;
        Some(Self {
            tasks,
            thread: handle.thread().clone(),
        })
    }
}

impl Drop for Helper {
    fn drop(&mut self) {
        self.tasks.stop.store(true, Ordering::SeqCst);
        self.thread.unpark();
    }
}

/// A slot's lock; a slot poisoned by a panic (handed on by [`ContactTasks::dispatch`]) holds
/// plain data still readable.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

fn lock_read<T>(m: &RwLock<T>) -> std::sync::RwLockReadGuard<'_, T> {
    m.read().unwrap_or_else(|e| e.into_inner())
}

fn lock_write<T>(m: &RwLock<T>) -> std::sync::RwLockWriteGuard<'_, T> {
    m.write().unwrap_or_else(|e| e.into_inner())
}
