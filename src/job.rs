//! Incremental work: a long algorithm as a job stepped in slices, so the museum's frame never
//! stutters and a visitor watches the work happen. The command line runs the same job with an
//! unlimited budget; a job stepped in small budgets gives exactly the result of one big step.

/// How much work a step may do, in the job's own units (an ICP iteration, a slice of frames…).
#[derive(Clone, Copy, Debug)]
pub struct Budget {
    pub units: u64,
}

impl Budget {
    pub fn units(units: u64) -> Budget {
        Budget { units }
    }
    pub fn unlimited() -> Budget {
        Budget { units: u64::MAX }
    }
    /// Takes one unit if there is one left.
    pub fn take(&mut self) -> bool {
        if self.units == 0 {
            return false;
        }
        self.units -= 1;
        true
    }
}

/// How far a job has come, for progress bars: `done` of `total` units, and what it is doing.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    pub done: u64,
    pub total: u64,
    pub stage: &'static str,
}

#[derive(Debug)]
pub enum Step<T> {
    Working(Progress),
    Done(T),
}

pub trait Job {
    type Output;
    fn step(&mut self, budget: &mut Budget) -> Step<Self::Output>;

    /// Runs to the end with an unlimited budget.
    fn run(&mut self) -> Self::Output {
        loop {
            if let Step::Done(out) = self.step(&mut Budget::unlimited()) {
                return out;
            }
        }
    }
}
