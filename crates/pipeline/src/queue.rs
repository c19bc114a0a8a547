//! Jobs started in the order given, each by the next free worker: rayon splits a list in
//! halves, so the slowest polars (the lowest Reynolds numbers, listed first) landed on one
//! thread together and the other sat idle at the end.

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// `f` of every job, on as many threads as rayon's pool has, started in list order;
/// the results in list order.
pub(crate) fn in_order<T: Sync, R: Send>(jobs: &[T], f: impl Fn(&T) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<(usize, R)>> = Mutex::new(Vec::with_capacity(jobs.len()));
    let workers = rayon::current_num_threads().clamp(1, jobs.len().max(1));
    std::thread::scope(|s| {
        for _ in 0..workers {
            s.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(job) = jobs.get(i) else { break };
                    let r = f(job);
                    if let Ok(mut d) = done.lock() {
                        d.push((i, r));
                    }
                }
            });
        }
    });
    let mut done = done.into_inner().unwrap_or_else(|e| e.into_inner());
    done.sort_by_key(|d| d.0);
    done.into_iter().map(|d| d.1).collect()
}

#[cfg(test)]
mod tests {
    use super::in_order;
    use std::sync::Mutex;

    #[test]
    fn every_job_once_results_in_order_started_in_order() {
        let started = Mutex::new(vec![]);
        let jobs: Vec<u64> = (0..40).collect();
        let out = in_order(&jobs, |&j| {
            started.lock().unwrap().push(j);
            std::thread::sleep(std::time::Duration::from_millis(40 - j));
            j * j
        });
        assert_eq!(out, jobs.iter().map(|j| j * j).collect::<Vec<_>>());
        let started = started.into_inner().unwrap();
        // Each worker takes the next job when it is free: the first few start first.
        let workers = rayon::current_num_threads().min(40);
        let mut first: Vec<u64> = started[..workers].to_vec();
        first.sort_unstable();
        assert_eq!(first, (0..workers as u64).collect::<Vec<_>>());
        assert_eq!(in_order(&Vec::<u64>::new(), |&j| j), Vec::<u64>::new());
    }
}
