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

/// Work done on a thread of its own, so a heavy unit (measuring a body, decomposing a garment,
/// reading a file) never holds up the museum's frame: the one way the museum works off its
/// frame. What the work has so far comes through a bounded channel with its progress, then its
/// result; the owner polls without waiting. Dropping the handle stops the work at its next
/// message. A `Job` is stepped a unit at a time ([`Background::start`]); other work is a closure
/// given an [`Outbox`] ([`Background::spawn`]).
pub struct Background<O, S> {
    /// Behind a mutex only so the handle can sit in shared places (an ECS component).
    notices: std::sync::Mutex<std::sync::mpsc::Receiver<Notice<O, S>>>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    /// The thread has ended (a result came, or it was lost).
    ended: std::sync::atomic::AtomicBool,
}

/// What the work sends: how far it has come and what to show of it, then its result; or that
/// it ended without one (it panicked).
#[derive(Debug)]
pub enum Notice<O, S> {
    Working(Progress, S),
    Done(O),
    Lost,
}

/// Where background work sends what it has so far.
pub struct Outbox<O, S> {
    tx: std::sync::mpsc::SyncSender<Notice<O, S>>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl<O, S> Outbox<O, S> {
    /// Sends `show` with `progress`; false when nobody listens any more (the work should stop).
    pub fn send(&self, progress: Progress, show: S) -> bool {
        !self.stop.load(std::sync::atomic::Ordering::Relaxed)
            && self.tx.send(Notice::Working(progress, show)).is_ok()
    }
}

impl<O: Send + 'static, S: Send + 'static> Background<O, S> {
    /// Runs `work` on its own thread; what it returns is the result.
    pub fn spawn(work: impl FnOnce(&Outbox<O, S>) -> O + Send + 'static) -> Background<O, S> {
        Background::spawn_or_stop(move |outbox| Some(work(outbox)))
    }

    /// As `spawn`; work that returns `None` was stopped (nobody listened) and sends no result.
    pub fn spawn_or_stop(
        work: impl FnOnce(&Outbox<O, S>) -> Option<O> + Send + 'static,
    ) -> Background<O, S> {
        let (tx, rx) = std::sync::mpsc::sync_channel(4);
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let outbox = Outbox {
            tx,
            stop: stop.clone(),
        };
        std::thread::spawn(move || {
            if let Some(out) = work(&outbox) {
                let _ = outbox.tx.send(Notice::Done(out));
            }
        });
        Background {
            notices: std::sync::Mutex::new(rx),
            stop,
            ended: std::sync::atomic::AtomicBool::new(false),
        }
    }

    /// Steps `job` a unit at a time on its own thread; after each unit, `look` takes what the
    /// owner wants to show (the garment as it is now) and sends it with the progress.
    pub fn start<J>(mut job: J, mut look: impl FnMut(&J) -> S + Send + 'static) -> Background<O, S>
    where
        J: Job<Output = O> + Send + 'static,
    {
        Background::spawn_or_stop(move |outbox| {
            loop {
                match job.step(&mut Budget::units(1)) {
                    Step::Working(p) => {
                        if !outbox.send(p, look(&job)) {
                            return None;
                        }
                    }
                    Step::Done(out) => return Some(out),
                }
            }
        })
    }

    /// Everything sent since the last poll, oldest first; `Lost` once if the work ended without
    /// a result.
    pub fn poll(&self) -> Vec<Notice<O, S>> {
        use std::sync::atomic::Ordering::Relaxed;
        let Ok(rx) = self.notices.lock() else {
            return Vec::new();
        };
        let mut out = Vec::new();
        loop {
            match rx.try_recv() {
                Ok(n) => {
                    if matches!(n, Notice::Done(_)) {
                        self.ended.store(true, Relaxed);
                    }
                    out.push(n);
                }
                Err(std::sync::mpsc::TryRecvError::Empty) => break,
                Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                    if !self.ended.swap(true, Relaxed) {
                        out.push(Notice::Lost);
                    }
                    break;
                }
            }
        }
        out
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
                    Notice::Working(p, at) => {
                        assert_eq!(p.done, at);
                        seen.push(at);
                    }
                    Notice::Done(o) => done = Some(o),
                    Notice::Lost => panic!("the job was lost"),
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

    /// One-off work sends what it has, then its result; work that panics is reported lost,
    /// once.
    #[test]
    fn spawned_work_reports_its_result_or_that_it_was_lost() {
        let bg: Background<u32, u32> = Background::spawn(|out| {
            for k in 0..3 {
                let p = Progress {
                    done: k,
                    total: 3,
                    stage: "adding",
                };
                assert!(out.send(p, k as u32));
            }
            7
        });
        let mut seen = Vec::new();
        let got = loop {
            let mut got = None;
            for n in bg.poll() {
                match n {
                    Notice::Working(_, k) => seen.push(k),
                    Notice::Done(v) => got = Some(v),
                    Notice::Lost => panic!("not lost"),
                }
            }
            if let Some(v) = got {
                break v;
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        };
        assert_eq!((got, seen), (7, vec![0, 1, 2]));
        assert!(bg.poll().is_empty(), "nothing after the result");

        let lost: Background<u32, ()> = Background::spawn(|_| panic!("a reader's bug"));
        let mut notices = Vec::new();
        for _ in 0..2000 {
            notices.extend(lost.poll());
            if !notices.is_empty() {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(1));
        }
        assert!(matches!(notices.as_slice(), [Notice::Lost]), "{notices:?}");
        assert!(lost.poll().is_empty(), "lost is said once");
    }
}
