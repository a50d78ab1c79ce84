//! The clock of the time budget: the CPU time of the calling thread (default) or the
//! wall clock.
//!
//! Why CPU time by default: on a loaded machine the operating system deschedules the
//! solving thread, and a wall-clock budget then counts time in which the solver did not
//! run. Measured in session 2 (docs/inverse_kinematics.md): with 5 ms of wall clock and
//! the machine's load average ≈ 20 on 2 cores, 0.3–0.8 % of the targets failed after
//! 0–8 restarts that take 0.1–1 ms unloaded. With the thread's CPU time the budget is
//! the solver's own work, whatever else runs: the success rate no longer depends on
//! the load. The wall clock ([`BudgetClock::Wall`]) remains for a caller who needs a
//! bound on latency (a control loop): then a descheduled solve ends early.

use std::time::Instant;

/// Which clock [`super::IkOptions::time_budget`] counts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BudgetClock {
    /// CPU time consumed by the calling thread (`CLOCK_THREAD_CPUTIME_ID`); where the
    /// platform has no such clock, the wall clock.
    #[default]
    ThreadCpu,
    /// Elapsed real time.
    Wall,
}

impl BudgetClock {
    pub fn name(&self) -> &'static str {
        match self {
            BudgetClock::ThreadCpu => "cpu",
            BudgetClock::Wall => "wall",
        }
    }
}

/// CPU time of the calling thread (s), if the platform provides it.
#[cfg(unix)]
pub fn thread_cpu_time() -> Option<f64> {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec to a valid, exclusively borrowed location.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    (rc == 0).then_some(ts.tv_sec as f64 + 1e-9 * ts.tv_nsec as f64)
}

/// CPU time of the calling thread (s), if the platform provides it.
#[cfg(not(unix))]
pub fn thread_cpu_time() -> Option<f64> {
    None
}

/// Wall and thread-CPU time since the start of a solve.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Stopwatch {
    wall: Instant,
    cpu: Option<f64>,
    clock: BudgetClock,
}

impl Stopwatch {
    pub fn start(clock: BudgetClock) -> Self {
        Stopwatch { wall: Instant::now(), cpu: thread_cpu_time(), clock }
    }

    /// Elapsed wall-clock time (s).
    pub fn wall(&self) -> f64 {
        self.wall.elapsed().as_secs_f64()
    }

    /// Elapsed CPU time of this thread (s); the wall time where there is no CPU clock.
    pub fn cpu(&self) -> f64 {
        match (self.cpu, thread_cpu_time()) {
            (Some(t0), Some(t)) => t - t0,
            _ => self.wall(),
        }
    }

    /// Elapsed time on the budget's clock (s).
    pub fn budget_elapsed(&self) -> f64 {
        match self.clock {
            BudgetClock::ThreadCpu => self.cpu(),
            BudgetClock::Wall => self.wall(),
        }
    }

    /// Whether `budget` (s) is spent on the budget's clock. A thread's CPU time never
    /// exceeds the elapsed time, so the (cheap, vDSO) wall clock answers while it is below
    /// the budget, and the CPU clock (a system call) is read only after that.
    pub fn spent(&self, budget: f64) -> bool {
        self.wall() >= budget && self.budget_elapsed() >= budget
    }
}
