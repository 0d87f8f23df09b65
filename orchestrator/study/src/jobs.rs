//! How many worker threads a batch command (`sweep`, `report`, and any later one such as `tune`)
//! starts: one rule for all of them.

use crate::StudyError;

/// The most worker threads a command starts. Above the hardware threads of today's largest
/// two-socket servers (768); every thread is a real OS thread with its own stack, started
/// before the first run, so the request is refused rather than obeyed beyond this.
pub const MAX_JOBS: usize = 1024;

/// The worker threads for `requested` (`None`: the available parallelism); 0 and more than
/// [`MAX_JOBS`] are refused. `option` names the setting in the message (`--jobs`).
pub fn worker_threads(requested: Option<usize>, option: &str) -> Result<usize, StudyError> {
    match requested {
        None => Ok(std::thread::available_parallelism().map_or(1, |n| n.get())),
        Some(0) => Err(StudyError(format!(
            "{option} 0: at least 1 worker thread is needed"
        ))),
        Some(n) if n > MAX_JOBS => Err(StudyError(format!(
            "{option} {n}: at most {MAX_JOBS} worker threads (this machine has {})",
            std::thread::available_parallelism().map_or(1, |n| n.get())
        ))),
        Some(n) => Ok(n),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_and_too_many_are_refused() {
        assert!(worker_threads(None, "--jobs").unwrap() >= 1);
        assert_eq!(worker_threads(Some(1), "--jobs").unwrap(), 1);
        assert_eq!(worker_threads(Some(MAX_JOBS), "--jobs").unwrap(), MAX_JOBS);
        let e = worker_threads(Some(0), "--jobs").unwrap_err().0;
        assert!(e.starts_with("--jobs 0: at least 1"), "{e}");
        let e = worker_threads(Some(100_000), "jobs").unwrap_err().0;
        assert!(e.starts_with("jobs 100000: at most 1024"), "{e}");
    }
}
