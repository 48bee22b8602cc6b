//! A work queue on the rayon pool for a few long, uneven jobs (candidates' P3 runs, a plan's
//! stages): rayon's indexed iterators split the jobs into fixed halves per thread, so one
//! thread can finish early while the other still holds several; here each thread takes the
//! next job not yet started, in the order given.

use rayon::prelude::*;

/// Runs `jobs` on the rayon pool, starting them in the order `priority` (a permutation of the
/// job indices): each thread takes the next job not yet started (where an indexed parallel
/// iterator hands each thread a fixed half). The results come back in the jobs' order.
pub(crate) fn in_priority_order<T: Send, R: Send>(
    jobs: Vec<T>,
    priority: &[usize],
    f: impl Fn(T) -> R + Sync,
) -> Vec<R> {
    use std::sync::Mutex;
    use std::sync::atomic::{AtomicUsize, Ordering};
    let n = jobs.len();
    assert_eq!(priority.len(), n, "the priority lists every job");
    let jobs: Vec<Mutex<Option<T>>> = jobs.into_iter().map(|j| Mutex::new(Some(j))).collect();
    let results: Vec<Mutex<Option<R>>> = (0..n).map(|_| Mutex::new(None)).collect();
    let next = AtomicUsize::new(0);
    let workers = rayon::current_num_threads().clamp(1, n.max(1));
    (0..workers).into_par_iter().for_each(|_| {
        loop {
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= n {
                break;
            }
            let i = priority[k];
            let job = jobs[i].lock().expect("no job panicked").take();
            let r = f(job.expect("each job is taken once"));
            *results[i].lock().expect("no job panicked") = Some(r);
        }
    });
    results
        .into_iter()
        .map(|r| {
            r.into_inner()
                .expect("no job panicked")
                .expect("every job ran")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_job_runs_once_and_results_keep_the_jobs_order() {
        let jobs: Vec<u64> = (0..37).map(|j| j * 3).collect();
        let priority: Vec<usize> = (0..37).rev().collect();
        let out = in_priority_order(jobs.clone(), &priority, |j| j * j);
        assert_eq!(out, jobs.iter().map(|j| j * j).collect::<Vec<_>>());
        assert!(in_priority_order(Vec::<u8>::new(), &[], |j| j).is_empty());
    }
}
