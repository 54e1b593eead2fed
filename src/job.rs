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

/// A job stepped on a thread of its own, one unit at a time, so a heavy unit (measuring a body,
/// decomposing a garment) never holds up the museum's frame. After each unit, `look` takes what
/// the owner wants to show (the garment as it is now) and sends it with the progress through a
/// bounded channel; the owner polls without waiting. Dropping the handle stops the job at its
/// next unit.
pub struct Background<O, S> {
    /// Behind a mutex only so the handle can sit in shared places (an ECS component).
    updates: std::sync::Mutex<std::sync::mpsc::Receiver<Update<O, S>>>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

#[derive(Debug)]
pub enum Update<O, S> {
    Working(Progress, S),
    Done(O),
}

impl<O: Send + 'static, S: Send + 'static> Background<O, S> {
    pub fn start<J>(mut job: J, mut look: impl FnMut(&J) -> S + Send + 'static) -> Background<O, S>
    where
        J: Job<Output = O> + Send + 'static,
    {
        let (tx, rx) = std::sync::mpsc::sync_channel(4);
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let halt = stop.clone();
        std::thread::spawn(move || {
            loop {
                if halt.load(std::sync::atomic::Ordering::Relaxed) {
                    return;
                }
                let update = match job.step(&mut Budget::units(1)) {
                    Step::Working(p) => Update::Working(p, look(&job)),
                    Step::Done(out) => {
                        let _ = tx.send(Update::Done(out));
                        return;
                    }
                };
                if tx.send(update).is_err() {
                    return;
                }
            }
        });
        Background {
            updates: std::sync::Mutex::new(rx),
            stop,
        }
    }

    /// Everything sent since the last poll, oldest first.
    pub fn poll(&self) -> Vec<Update<O, S>> {
        match self.updates.lock() {
            Ok(rx) => rx.try_iter().collect(),
            Err(_) => Vec::new(),
        }
    }
}

impl<O, S> Drop for Background<O, S> {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Counts to `n`, one a unit.
    struct Count {
        at: u64,
        n: u64,
    }
    impl Job for Count {
        type Output = u64;
        fn step(&mut self, budget: &mut Budget) -> Step<u64> {
            while self.at < self.n {
                if !budget.take() {
                    return Step::Working(Progress {
                        done: self.at,
                        total: self.n,
                        stage: "counting",
                    });
                }
                self.at += 1;
            }
            Step::Done(self.at * 10)
        }
    }

    #[test]
    fn a_background_job_reports_every_unit_then_its_result() {
        let bg = Background::start(Count { at: 0, n: 5 }, |c| c.at);
        let mut seen = Vec::new();
        let out = loop {
            let mut done = None;
            for u in bg.poll() {
                match u {
                    Update::Working(p, at) => {
                        assert_eq!(p.done, at);
                        seen.push(at);
                    }
                    Update::Done(o) => done = Some(o),
                }
            }
            if let Some(o) = done {
                break o;
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        };
        assert_eq!(out, 50);
        assert_eq!(seen, vec![1, 2, 3, 4]);
    }
}
