//! Clocks and the process's resource usage.
//!
//! Wall time is what a user waits for, but on a shared machine it also counts the time
//! this process waited for a core; CPU time (user + system, all threads) does not, so
//! every report carries both.

use std::time::Instant;

/// Seconds since `start`, as the JSON reports carry them.
pub fn seconds_since(start: Instant) -> f64 {
    start.elapsed().as_secs_f64()
}

/// getrusage(RUSAGE_SELF) at one moment.
#[derive(Debug, Clone, Copy)]
pub struct Usage {
    /// User + system CPU seconds of every thread so far.
    pub cpu_s: f64,
    /// The system (kernel) part of `cpu_s`: page faults, page-cache copies, write-back.
    pub sys_s: f64,
    /// Peak resident set size so far (or since [`reset_peak_rss`]), MiB: the figure
    /// `/usr/bin/time -v` prints as "Maximum resident set size".
    pub peak_rss_mib: f64,
}

/// Start the peak-RSS high-water mark afresh from the current RSS, so that a job's peak
/// does not include memory freed before it started (the benchmark's own input building).
/// Linux only (/proc/self/clear_refs, value 5); returns false where that is unavailable,
/// and peaks then count from process start.
pub fn reset_peak_rss() -> bool {
    cfg!(target_os = "linux")
        && std::fs::write("/proc/self/clear_refs", "5").is_ok()
        && linux_peak_rss_mib().is_some()
}

/// VmHWM from /proc/self/status (the peak that `reset_peak_rss` resets), MiB.
fn linux_peak_rss_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

impl Usage {
    pub fn now() -> Usage {
        // SAFETY: getrusage only writes into the zeroed struct we own; RUSAGE_SELF is valid.
        let (usage, ok) = unsafe {
            let mut usage: libc::rusage = std::mem::zeroed();
            let ok = libc::getrusage(libc::RUSAGE_SELF, &mut usage) == 0;
            (usage, ok)
        };
        if !ok {
            return Usage {
                cpu_s: f64::NAN,
                sys_s: f64::NAN,
                peak_rss_mib: f64::NAN,
            };
        }
        let seconds = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
        // Linux reports ru_maxrss in KiB, macOS in bytes; Linux's VmHWM can be reset.
        let bytes_per_unit = if cfg!(target_os = "macos") {
            1.0
        } else {
            1024.0
        };
        let peak_rss_mib = linux_peak_rss_mib()
            .unwrap_or(usage.ru_maxrss as f64 * bytes_per_unit / (1024.0 * 1024.0));
        Usage {
            cpu_s: seconds(usage.ru_utime) + seconds(usage.ru_stime),
            sys_s: seconds(usage.ru_stime),
            peak_rss_mib,
        }
    }

    /// CPU seconds spent since `earlier`.
    pub fn cpu_since(&self, earlier: &Usage) -> f64 {
        self.cpu_s - earlier.cpu_s
    }
}

/// The process's CPU time and peak RSS sampled every few milliseconds by a background
/// thread, so a stretch of wall time (a layer, between two saves) can be charged its CPU
/// seconds, and the stretch where the peak memory grew can be found.
pub struct CpuTimeline {
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    sampler: Option<std::thread::JoinHandle<Vec<(std::time::SystemTime, Usage)>>>,
}

/// Fine enough for layers that take tens of milliseconds; the sampler's own getrusage
/// calls cost about a microsecond each.
const SAMPLE_EVERY: std::time::Duration = std::time::Duration::from_millis(5);

impl CpuTimeline {
    pub fn start() -> CpuTimeline {
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let flag = stop.clone();
        let sampler = std::thread::spawn(move || {
            let mut samples = Vec::new();
            while !flag.load(std::sync::atomic::Ordering::Relaxed) {
                samples.push((std::time::SystemTime::now(), Usage::now()));
                std::thread::sleep(SAMPLE_EVERY);
            }
            samples.push((std::time::SystemTime::now(), Usage::now()));
            samples
        });
        CpuTimeline {
            stop,
            sampler: Some(sampler),
        }
    }

    /// Stop sampling; the samples in time order.
    pub fn finish(mut self) -> CpuSamples {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
        CpuSamples(
            self.sampler
                .take()
                .and_then(|s| s.join().ok())
                .unwrap_or_default(),
        )
    }
}

impl Drop for CpuTimeline {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::Relaxed);
    }
}

/// (wall clock, usage so far) pairs in time order.
pub struct CpuSamples(Vec<(std::time::SystemTime, Usage)>);

impl CpuSamples {
    /// Usage at `when`: the last sample taken at or before it (None before the first).
    pub fn at(&self, when: std::time::SystemTime) -> Option<Usage> {
        let after = self.0.partition_point(|(t, _)| *t <= when);
        after.checked_sub(1).map(|i| self.0[i].1)
    }

    /// CPU seconds spent between two moments of the sampled stretch.
    pub fn between(&self, from: std::time::SystemTime, to: std::time::SystemTime) -> Option<f64> {
        let start = self.at(from).or_else(|| self.0.first().map(|s| s.1))?;
        Some(self.at(to)?.cpu_since(&start))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, SystemTime};

    #[test]
    fn cpu_samples_charge_the_stretch_between_two_moments() {
        let t0 = SystemTime::UNIX_EPOCH + Duration::from_secs(1000);
        let s = |dt: u64, cpu_s: f64| {
            (
                t0 + Duration::from_millis(dt),
                Usage {
                    cpu_s,
                    sys_s: 0.0,
                    peak_rss_mib: 100.0 + dt as f64,
                },
            )
        };
        let samples = CpuSamples(vec![s(0, 1.0), s(10, 1.5), s(20, 1.5), s(30, 2.25)]);
        assert_eq!(
            samples
                .at(t0 + Duration::from_millis(15))
                .map(|u| (u.cpu_s, u.peak_rss_mib)),
            Some((1.5, 110.0))
        );
        assert!(samples.at(t0 - Duration::from_millis(1)).is_none());
        assert_eq!(
            samples.between(
                t0 + Duration::from_millis(5),
                t0 + Duration::from_millis(35)
            ),
            Some(1.25)
        );
    }

    /// VmRSS now, MiB (Linux), to compare a freshly reset peak with.
    fn current_rss_mib() -> Option<f64> {
        let status = std::fs::read_to_string("/proc/self/status").ok()?;
        let line = status.lines().find(|l| l.starts_with("VmRSS:"))?;
        Some(line.split_whitespace().nth(1)?.parse::<f64>().ok()? / 1024.0)
    }

    #[test]
    fn a_reset_peak_forgets_memory_freed_before_it() {
        let big = vec![1u8; 256 << 20];
        std::hint::black_box(&big);
        drop(big);
        if !reset_peak_rss() {
            eprintln!(
                "SKIP a_reset_peak_forgets_memory_freed_before_it: no /proc/self/clear_refs here"
            );
            return;
        }
        let peak = Usage::now().peak_rss_mib;
        let current = current_rss_mib().expect("VmRSS next to VmHWM");
        // The 256 MiB are gone from the peak: it restarted at the current RSS (other tests'
        // threads may have grown it a little since).
        assert!(
            peak < current + 64.0,
            "peak {peak} MiB after the reset, RSS {current} MiB"
        );
    }

    #[test]
    fn busy_work_shows_up_as_cpu_time() {
        let timeline = CpuTimeline::start();
        let from = SystemTime::now();
        let spin_until = Instant::now() + Duration::from_millis(60);
        let mut x = 0u64;
        while Instant::now() < spin_until {
            x = std::hint::black_box(x.wrapping_mul(6364136223846793005).wrapping_add(1));
        }
        let to = SystemTime::now();
        std::thread::sleep(Duration::from_millis(12));
        let samples = timeline.finish();
        let cpu = samples.between(from, to).expect("sampled");
        // 60 ms of spinning, less what the scheduler took away; never more than wall time x2 cores.
        assert!(
            cpu > 0.005 && cpu < 0.2,
            "cpu {cpu} s for 60 ms of spinning"
        );
    }
}
