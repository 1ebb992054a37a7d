//! Scheduling of independent block tasks over the threads of the current
//! rayon pool: longest first from a shared queue (greedy list scheduling,
//! Graham 1969), with the cost of each block taken from its measured time in
//! the previous step.
//!
//! The blocks of a DSMC step are independent (each writes only its own
//! slices and its own leaver lists; every random stream is keyed by seed,
//! step and cell or block), so the order in which they run changes nothing in
//! the results: it only decides how long the threads wait for each other at
//! the end of the step. Rayon's recursive halving gives the first half of a
//! list to one thread; on a slab whose cold side holds twice the particles of
//! the hot side that left up to 13% of two threads idle. Taking the blocks
//! longest first from one queue leaves at most about the shortest block's
//! time idle (`docs/derivations/dsmc_performance.md`, section 12).

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Busy and elapsed time of the scheduled passes, for the parallel efficiency
/// `busy / (threads * elapsed)`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PassStats {
    /// Seconds spent inside the block tasks, summed over the threads.
    pub busy_s: f64,
    /// Wall-clock seconds of the passes times the number of threads.
    pub capacity_s: f64,
}

impl PassStats {
    /// Fraction of the threads' time spent in block tasks (1 = no waiting).
    pub fn efficiency(&self) -> Option<f64> {
        (self.capacity_s > 0.0).then(|| self.busy_s / self.capacity_s)
    }
}

/// The indices `0..cost.len()` by decreasing cost (ties and non-finite costs
/// by index).
fn longest_first(cost: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..cost.len()).collect();
    let key = |i: usize| if cost[i].is_finite() { cost[i] } else { 0.0 };
    order.sort_by(|&a, &b| key(b).total_cmp(&key(a)).then(a.cmp(&b)));
    order
}

/// Run `task` on every item, longest first by `cost` (one entry per item),
/// on the threads of the current rayon pool. Returns the results in item
/// order; `cost` is overwritten with the measured seconds of each task and
/// `stats` accumulates the busy and wall time. Items left unprocessed by a
/// panicking task propagate the panic (as rayon does).
pub fn run_longest_first<T, R, F>(
    items: Vec<T>,
    cost: &mut [f64],
    stats: &mut PassStats,
    task: F,
) -> Vec<R>
where
    T: Send,
    R: Send,
    F: Fn(T) -> R + Sync,
{
    let n = items.len();
    debug_assert_eq!(cost.len(), n);
    let order = longest_first(cost);
    let threads = rayon::current_num_threads().clamp(1, n.max(1));
    let start = Instant::now();
    let mut out: Vec<Option<(R, f64)>> = Vec::with_capacity(n);
    if threads == 1 {
        let mut items: Vec<Option<T>> = items.into_iter().map(Some).collect();
        out.resize_with(n, || None);
        for &i in &order {
            if let Some(it) = items[i].take() {
                let t = Instant::now();
                let r = task(it);
                out[i] = Some((r, t.elapsed().as_secs_f64()));
            }
        }
    } else {
        let slots: Vec<Mutex<Option<T>>> = items.into_iter().map(|t| Mutex::new(Some(t))).collect();
        let done: Vec<Mutex<Option<(R, f64)>>> = (0..n).map(|_| Mutex::new(None)).collect();
        let next = AtomicUsize::new(0);
        let worker = || {
            loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                let Some(&i) = order.get(k) else { break };
                let item = slots[i].lock().unwrap_or_else(|e| e.into_inner()).take();
                if let Some(it) = item {
                    let t = Instant::now();
                    let r = task(it);
                    let s = t.elapsed().as_secs_f64();
                    *done[i].lock().unwrap_or_else(|e| e.into_inner()) = Some((r, s));
                }
            }
        };
        rayon::scope(|sc| {
            for _ in 1..threads {
                sc.spawn(|_| worker());
            }
            worker();
        });
        out = done
            .into_iter()
            .map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner()))
            .collect();
    }
    let wall = start.elapsed().as_secs_f64();
    stats.capacity_s += wall * threads as f64;
    let mut results = Vec::with_capacity(n);
    for (i, o) in out.into_iter().enumerate() {
        let (r, s) = o.expect("every block task ran once");
        cost[i] = s;
        stats.busy_s += s;
        results.push(r);
    }
    results
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn longest_first_orders_by_decreasing_cost_then_index() {
        assert_eq!(
            longest_first(&[1.0, 3.0, f64::NAN, 3.0, 2.0]),
            vec![1, 3, 4, 0, 2]
        );
    }

    #[test]
    fn results_come_back_in_item_order_for_any_thread_count() {
        for threads in [1, 2, 3] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let items: Vec<u64> = (0..37).collect();
            let mut cost: Vec<f64> = (0..37).map(|i| ((i * 7) % 11) as f64).collect();
            let mut stats = PassStats::default();
            let r = pool.install(|| run_longest_first(items, &mut cost, &mut stats, |x| x * x));
            assert_eq!(r, (0..37u64).map(|x| x * x).collect::<Vec<_>>());
            assert!(cost.iter().all(|&c| c >= 0.0));
            let e = stats.efficiency().expect("measured");
            assert!(e > 0.0 && e <= 1.0 + 1e-9, "efficiency {e}");
        }
    }
}
