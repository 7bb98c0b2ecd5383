//! What the benchmarks of this directory share: a one-thread render, thread CPU time, medians, the load.

use std::time::Duration;

use snell_core::{Renderer, Rgb, Stats};

/// Renders the whole image on this thread, span by span, as a single-threaded host or a device does.
pub fn render_here(r: &Renderer<'_, '_, f32>, w: u32, h: u32) -> Stats {
    let rays = r.camera_rays(w, h).expect("peer cameras are valid");
    let mut row = vec![Rgb::BLACK; w as usize];
    let mut stats = Stats::default();
    for y in 0..h {
        r.render_span(&rays, 0, y, &mut row, &mut stats);
    }
    std::hint::black_box(&row);
    stats
}

/// CPU time consumed by this thread so far.
pub fn thread_cpu() -> Duration {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: clock_gettime writes one timespec through a pointer to a live local.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime(CLOCK_THREAD_CPUTIME_ID)");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

pub fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

pub fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

pub fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}
