//! Scheduling of independent block tasks over the threads of the current
//! rayon pool: contiguous segments of equal measured cost, one per thread,
//! each walked in order by its owner, with idle threads taking blocks from
//! the far end of the segment that has the most left. The cost of each block
//! is its measured time in the previous step.
//!
//! The blocks of a DSMC step are independent (each writes only its own
//! slices and its own leaver lists; every random stream is keyed by seed,
//! step and cell or block), so the order in which they run changes nothing in
//! the results: it only decides how long the threads wait for each other at
//! the end of the step, and how much data crosses between the cores (a
//! block's arrivals are its neighbours' leavers, written in the previous
//! step by whichever thread ran the neighbour). Rayon's recursive halving is
//! contiguous but splits by count, and the cold side of a slab holds twice
//! the particles of the hot side; a shared longest-first queue balances but
//! interleaves neighbours between the cores, which cost 16% per core in the
//! 2-thread benchmark (`docs/derivations/dsmc_performance.md`, section 12).

use std::sync::Mutex;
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

/// Boundaries of `parts` contiguous segments of `cost` with about equal
/// sums (`parts + 1` indices from 0 to `cost.len()`); negative or non-finite
/// costs count as 0, and all-zero costs split by count.
fn segments(cost: &[f64], parts: usize) -> Vec<usize> {
    let n = cost.len();
    let c: Vec<f64> = cost
        .iter()
        .map(|&x| if x.is_finite() && x > 0.0 { x } else { 0.0 })
        .collect();
    let total: f64 = c.iter().sum();
    let mut bounds = vec![0usize; parts + 1];
    bounds[parts] = n;
    if total <= 0.0 {
        for (t, b) in bounds.iter_mut().enumerate().take(parts).skip(1) {
            *b = t * n / parts;
        }
        return bounds;
    }
    let (mut acc, mut i) = (0.0, 0usize);
    for t in 1..parts {
        let target = total * t as f64 / parts as f64;
        // end the segment where the running sum is closest to its target
        while i < n && acc + c[i] <= target {
            acc += c[i];
            i += 1;
        }
        if i < n && (acc + c[i] - target) < (target - acc) {
            acc += c[i];
            i += 1;
        }
        bounds[t] = i.max(bounds[t - 1]);
    }
    bounds
}

/// The next item of the non-empty segment `g = (lo, hi)`: its first (`from_end`
/// false) or its last.
fn take(g: &mut (usize, usize), from_end: bool) -> usize {
    if from_end {
        g.1 -= 1;
        g.1
    } else {
        g.0 += 1;
        g.0 - 1
    }
}

/// Run `task` on every item on the threads of the current rayon pool:
/// [`segments`] of equal `cost` (one entry per item), each walked in order by
/// one thread, idle threads taking items from the far end of the segment
/// with the most items left. With `reverse` every segment is walked from its
/// last item down (and taken from at its first): alternating the direction
/// from one pass to the next, a thread starts each pass on the items it
/// finished the last one with, whose data are still in its cache. The order
/// decides only which thread runs an item, and when. Returns the results in item order; `cost` is
/// overwritten with the measured seconds of each task and `stats`
/// accumulates the busy and wall time. A panicking task propagates its panic
/// (as rayon does).
pub fn run_balanced<T, R, F>(
    items: Vec<T>,
    cost: &mut [f64],
    stats: &mut PassStats,
    reverse: bool,
    task: F,
) -> Vec<R>
where
    T: Send,
    R: Send,
    F: Fn(T) -> R + Sync,
{
    let n = items.len();
    debug_assert_eq!(cost.len(), n);
    let threads = rayon::current_num_threads().clamp(1, n.max(1));
    let start = Instant::now();
    let out: Vec<Option<(R, f64)>> = if threads == 1 {
        let run = |it| {
            let t = Instant::now();
            let r = task(it);
            Some((r, t.elapsed().as_secs_f64()))
        };
        if reverse {
            let mut o: Vec<_> = items.into_iter().rev().map(run).collect();
            o.reverse();
            o
        } else {
            items.into_iter().map(run).collect()
        }
    } else {
        let bounds = segments(cost, threads);
        let segs: Vec<Mutex<(usize, usize)>> = (0..threads)
            .map(|t| Mutex::new((bounds[t], bounds[t + 1])))
            .collect();
        let lock = |m: &Mutex<(usize, usize)>| {
            // a poisoned lock only means another task panicked; the pair is valid
            *m.lock().unwrap_or_else(|e| e.into_inner())
        };
        let slots: Vec<Mutex<Option<T>>> = items.into_iter().map(|t| Mutex::new(Some(t))).collect();
        let done: Vec<Mutex<Option<(R, f64)>>> = (0..n).map(|_| Mutex::new(None)).collect();
        let next = |own: usize| -> Option<usize> {
            {
                let mut g = segs[own].lock().unwrap_or_else(|e| e.into_inner());
                if g.0 < g.1 {
                    return Some(take(&mut g, reverse));
                }
            }
            loop {
                // the segment with the most items left, from its far end
                let (best, left) = (0..threads)
                    .map(|s| {
                        let (lo, hi) = lock(&segs[s]);
                        (s, hi - lo)
                    })
                    .max_by_key(|&(s, left)| (left, std::cmp::Reverse(s)))?;
                if left == 0 {
                    return None;
                }
                let mut g = segs[best].lock().unwrap_or_else(|e| e.into_inner());
                if g.0 < g.1 {
                    return Some(take(&mut g, !reverse));
                }
            }
        };
        let worker = |own: usize| {
            while let Some(i) = next(own) {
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
            for t in 1..threads {
                let w = &worker;
                sc.spawn(move |_| w(t));
            }
            worker(0);
        });
        done.into_iter()
            .map(|m| m.into_inner().unwrap_or_else(|e| e.into_inner()))
            .collect()
    };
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
    fn segments_have_about_equal_cost_and_cover_all_items() {
        assert_eq!(segments(&[1.0; 8], 2), vec![0, 4, 8]);
        assert_eq!(segments(&[0.0; 7], 3), vec![0, 2, 4, 7]);
        // cold side twice as costly: the first segment is shorter
        let c: Vec<f64> = (0..16).map(|i| 2.0 - i as f64 / 15.0).collect();
        let b = segments(&c, 2);
        let (l, r): (f64, f64) = (c[..b[1]].iter().sum(), c[b[1]..].iter().sum());
        assert!(b[1] < 8 && (l - r).abs() <= 2.0, "{b:?} {l} {r}");
        assert_eq!(segments(&[f64::NAN, -1.0, 1.0, 1.0], 2), vec![0, 3, 4]);
        assert_eq!(segments(&[5.0], 3), vec![0, 0, 1, 1]);
    }

    #[test]
    fn results_come_back_in_item_order_for_any_thread_count() {
        for (threads, rev) in [1, 2, 3].into_iter().flat_map(|t| [(t, false), (t, true)]) {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .expect("pool");
            let items: Vec<u64> = (0..37).collect();
            let mut cost: Vec<f64> = (0..37).map(|i| ((i * 7) % 11) as f64).collect();
            let mut stats = PassStats::default();
            let r = pool.install(|| run_balanced(items, &mut cost, &mut stats, rev, |x| x * x));
            assert_eq!(r, (0..37u64).map(|x| x * x).collect::<Vec<_>>());
            assert!(cost.iter().all(|&c| c >= 0.0));
            let e = stats.efficiency().expect("measured");
            assert!(e > 0.0 && e <= 1.0 + 1e-9, "efficiency {e}");
        }
    }
}
