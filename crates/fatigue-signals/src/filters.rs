//! Digital filters: Butterworth design as second-order sections (SOS), zero-phase
//! forward-backward filtering, moving averages and decimation.
//!
//! The design follows the textbook route scipy's `butter(..., output="sos")` takes: analog
//! prototype poles on the unit circle, frequency pre-warping, bilinear transform, then one
//! biquad per conjugate pole pair. A band-pass is built as a high-pass cascaded with a
//! low-pass of the same order, which is numerically gentler than a single band transform
//! when the band is as wide as 0.5-40 Hz at 2048 Hz.

use std::f64::consts::PI;

/// One biquad: `b0 + b1 z^-1 + b2 z^-2` over `1 + a1 z^-1 + a2 z^-2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    pub b: [f64; 3],
    pub a: [f64; 3],
}

impl Section {
    /// Gain at DC (z = 1).
    fn dc_gain(&self) -> f64 {
        let den = self.a[0] + self.a[1] + self.a[2];
        if den.abs() < 1e-300 {
            0.0
        } else {
            (self.b[0] + self.b[1] + self.b[2]) / den
        }
    }
}

/// A cascade of biquads.
pub type Sos = Vec<Section>;

/// Which side of the cut-off a Butterworth passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pass {
    Low,
    High,
}

/// Butterworth low- or high-pass of `order` at `cutoff_hz`, as biquads.
/// The cut-off is clamped just inside (0, Nyquist) so a bad option cannot produce NaN.
pub fn butterworth(order: usize, cutoff_hz: f64, rate_hz: f64, pass: Pass) -> Sos {
    let order = order.max(1);
    let nyquist = rate_hz / 2.0;
    let cutoff = cutoff_hz.clamp(nyquist * 1e-6, nyquist * 0.999);
    // Pre-warp so the digital cut-off lands exactly where asked (bilinear transform).
    let warped = 2.0 * rate_hz * (PI * cutoff / rate_hz).tan();
    let two_fs = 2.0 * rate_hz;
    let mut sections = Vec::with_capacity(order.div_ceil(2));
    // Analog prototype poles p_k = exp(i*pi*(2k + n + 1) / 2n); take one of each conjugate pair.
    for k in 0..order / 2 {
        let theta = PI * (2 * k + order + 1) as f64 / (2 * order) as f64;
        let (re, im) = (theta.cos(), theta.sin());
        // Low-pass scales the prototype by the cut-off; high-pass inverts it (s -> wc / s).
        let (sr, si) = match pass {
            Pass::Low => (warped * re, warped * im),
            Pass::High => {
                let mag2 = re * re + im * im;
                (warped * re / mag2, -warped * im / mag2)
            }
        };
        // Bilinear: z = (2fs + s) / (2fs - s).
        let (nr, ni) = (two_fs + sr, si);
        let (dr, di) = (two_fs - sr, -si);
        let d2 = dr * dr + di * di;
        let zr = (nr * dr + ni * di) / d2;
        let zi = (ni * dr - nr * di) / d2;
        let a = [1.0, -2.0 * zr, zr * zr + zi * zi];
        sections.push(normalized_section(a, pass, true));
    }
    if order % 2 == 1 {
        // The real pole p = -1 maps to s = -wc for both low-pass (wc * p) and high-pass (wc / p).
        let s = -warped;
        let z = (two_fs + s) / (two_fs - s);
        sections.push(normalized_section([1.0, -z, 0.0], pass, false));
    }
    sections
}

/// Give a pole section its zeros (at z = -1 for low-pass, z = +1 for high-pass) and unit gain
/// in the pass band (DC or Nyquist).
fn normalized_section(a: [f64; 3], pass: Pass, second_order: bool) -> Section {
    let sign = match pass {
        Pass::Low => 1.0,
        Pass::High => -1.0,
    };
    if second_order {
        let zeros = [1.0, 2.0 * sign, 1.0];
        // |H| at z = sign: numerator is 4, denominator 1 + sign*a1 + a2.
        let gain = (a[0] + sign * a[1] + a[2]) / 4.0;
        Section {
            b: [gain * zeros[0], gain * zeros[1], gain * zeros[2]],
            a,
        }
    } else {
        let gain = (a[0] + sign * a[1]) / 2.0;
        Section {
            b: [gain, gain * sign, 0.0],
            a,
        }
    }
}

/// Band-pass as a Butterworth high-pass of `order` cascaded with a low-pass of `order`.
/// If the upper edge reaches Nyquist only the high-pass is kept.
pub fn bandpass(order: usize, low_hz: f64, high_hz: f64, rate_hz: f64) -> Sos {
    let mut sos = butterworth(order, low_hz, rate_hz, Pass::High);
    if high_hz < rate_hz / 2.0 * 0.95 {
        sos.extend(butterworth(order, high_hz, rate_hz, Pass::Low));
    }
    sos
}

/// Steady-state section states for a unit step, scaled through the cascade (scipy's sosfilt_zi).
fn steady_state(sos: &[Section]) -> Vec<[f64; 2]> {
    let mut scale = 1.0;
    sos.iter()
        .map(|s| {
            let g = s.dc_gain();
            // Transposed direct form II: y = b0 x + z1; z2 = b2 x - a2 y (x = 1, y = g).
            let state = [scale * (g - s.b[0]), scale * (s.b[2] - s.a[2] * g)];
            scale *= g;
            state
        })
        .collect()
}

/// Causal SOS filtering in place, starting from the given states (multiplied by `x0`).
fn sosfilt_in_place(sos: &[Section], zi: &[[f64; 2]], x0: f64, data: &mut [f64]) {
    for (section, state) in sos.iter().zip(zi) {
        let [b0, b1, b2] = section.b;
        let [_, a1, a2] = section.a;
        let (mut z1, mut z2) = (state[0] * x0, state[1] * x0);
        for v in data.iter_mut() {
            let x = *v;
            let y = b0 * x + z1;
            z1 = b1 * x - a1 * y + z2;
            z2 = b2 * x - a2 * y;
            *v = y;
        }
    }
}

/// Zero-phase forward-backward filtering, as scipy's `sosfiltfilt` does it: odd extension of
/// `3 * (2 * sections + 1)` samples at each end and steady-state initial conditions, so a
/// constant signal passes without a start-up transient.
pub fn sosfiltfilt(sos: &[Section], signal: &[f64]) -> Vec<f64> {
    sosfiltfilt_padded(sos, signal, 3 * (2 * sos.len() + 1))
}

/// [`sosfiltfilt`] with a chosen odd-extension length: slow high-passes (respiration drift)
/// need an extension as long as their time constant, or edges carry a transient.
pub fn sosfiltfilt_padded(sos: &[Section], signal: &[f64], pad: usize) -> Vec<f64> {
    let n = signal.len();
    if sos.is_empty() || n == 0 {
        return signal.to_vec();
    }
    let pad = pad.min(n.saturating_sub(1));
    let mut ext = Vec::with_capacity(n + 2 * pad);
    let (first, last) = (signal[0], signal[n - 1]);
    ext.extend((1..=pad).rev().map(|i| 2.0 * first - signal[i]));
    ext.extend_from_slice(signal);
    ext.extend((1..=pad).map(|i| 2.0 * last - signal[n - 1 - i]));
    let zi = steady_state(sos);
    let x0 = ext[0];
    sosfilt_in_place(sos, &zi, x0, &mut ext);
    ext.reverse();
    let y0 = ext[0];
    sosfilt_in_place(sos, &zi, y0, &mut ext);
    ext.reverse();
    ext.drain(..pad);
    ext.truncate(n);
    ext
}

/// Centred moving average over `window` samples (odd windows centre exactly); edges average
/// over the part of the window that exists, so the output has no start-up ramp.
pub fn moving_average(signal: &[f64], window: usize) -> Vec<f64> {
    let n = signal.len();
    if window <= 1 || n == 0 {
        return signal.to_vec();
    }
    let mut prefix = Vec::with_capacity(n + 1);
    prefix.push(0.0);
    let mut acc = 0.0;
    for &v in signal {
        acc += v;
        prefix.push(acc);
    }
    let half_before = window / 2;
    let half_after = window - 1 - half_before;
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(half_before);
            let hi = (i + half_after + 1).min(n);
            (prefix[hi] - prefix[lo]) / (hi - lo) as f64
        })
        .collect()
}

/// Input samples a block of [`decimate`] covers (2 MB of f64), margins aside: a streaming
/// reader holds one such block per channel it decimates.
const DECIMATE_BLOCK_INPUT: usize = 1 << 18;
/// Output samples filtered past each end of a block's core and dropped: 128 output samples
/// are 51 periods of the low-pass cutoff, long after its edge transient has died away.
const DECIMATE_MARGIN: usize = 128;

/// Low-pass (zero-phase, 4th order at 0.4 x the new rate, i.e. 0.8 x its Nyquist) and keep
/// every `factor`-th sample. A long signal is filtered a block at a time, so an hour at
/// 2048 Hz never needs a full-rate copy; blocks sample the same instants as one pass would.
pub fn decimate(signal: &[f64], factor: usize, rate_hz: f64) -> Vec<f64> {
    let mut decimator = Decimator::new(factor, rate_hz);
    // In pieces, so the decimator's buffer stays one block long.
    for piece in signal.chunks(DECIMATE_BLOCK_INPUT) {
        decimator.push(piece);
    }
    decimator.finish()
}

/// [`decimate`] as the samples arrive: a reader can decimate a channel while it reads it,
/// and never hold the channel at its recorded rate. It filters the same blocks as
/// [`decimate`], each once its window (core and both margins) has arrived, so the two give
/// the same samples.
#[derive(Debug, Clone)]
pub struct Decimator {
    factor: usize,
    sos: Vec<Section>,
    /// Output samples in each block's core.
    block: usize,
    /// Input samples from `buffer_start` on: what the blocks not yet filtered still need.
    buffer: Vec<f64>,
    buffer_start: usize,
    received: usize,
    /// Output index where the next block's core starts.
    next_core: usize,
    /// `received` at which the next block can be filtered.
    ready_at: usize,
    out: Vec<f64>,
}

impl Decimator {
    pub fn new(factor: usize, rate_hz: f64) -> Self {
        let block = (DECIMATE_BLOCK_INPUT / factor.max(1)).max(4 * DECIMATE_MARGIN);
        Self::with_block(factor, rate_hz, block)
    }

    fn with_block(factor: usize, rate_hz: f64, block: usize) -> Self {
        let factor = factor.max(1);
        let sos = if factor > 1 {
            butterworth(4, 0.4 * rate_hz / factor as f64, rate_hz, Pass::Low)
        } else {
            Vec::new()
        };
        // The first block waits until the signal is known to be longer than one filtering
        // pass covers: a short signal is filtered whole, in `finish`.
        // Saturating: an absurd declared rate (1e300 Hz) gives an absurd factor, and then
        // the whole signal is one block.
        let ready_at = ((block + 2 * DECIMATE_MARGIN).saturating_mul(factor)).saturating_add(1);
        Decimator {
            factor,
            sos,
            block,
            buffer: Vec::new(),
            buffer_start: 0,
            received: 0,
            next_core: 0,
            ready_at,
            out: Vec::new(),
        }
    }

    /// The next samples of the signal.
    pub fn push(&mut self, samples: &[f64]) {
        if self.factor == 1 {
            self.out.extend_from_slice(samples);
            return;
        }
        let mut rest = samples;
        while !rest.is_empty() {
            // Up to the moment the next block can be filtered, so the buffer stays a window long.
            let take = (self.ready_at - self.received).min(rest.len());
            self.buffer.extend_from_slice(&rest[..take]);
            self.received += take;
            rest = &rest[take..];
            if self.received >= self.ready_at {
                let last = self.next_core + self.block + DECIMATE_MARGIN;
                self.filter_block(last);
            }
        }
    }

    /// One sample; see [`Decimator::push`].
    pub fn push_one(&mut self, sample: f64) {
        if self.factor > 1 && self.received + 1 < self.ready_at {
            // The common case, kept cheap: a reader pushes every sample of an hour this way.
            self.buffer.push(sample);
            self.received += 1;
        } else {
            self.push(std::slice::from_ref(&sample));
        }
    }

    /// The decimated signal, `ceil(len / factor)` samples.
    pub fn finish(mut self) -> Vec<f64> {
        if self.factor == 1 {
            return self.out;
        }
        let n_out = self.received.div_ceil(self.factor);
        if self.next_core == 0 && n_out <= self.block + 2 * DECIMATE_MARGIN {
            let smooth = sosfiltfilt(&self.sos, &self.buffer);
            return smooth.into_iter().step_by(self.factor).collect();
        }
        while self.next_core < n_out {
            let last = (self.next_core + self.block + DECIMATE_MARGIN).min(n_out);
            self.filter_block(last);
        }
        self.out
    }

    /// Filter the window of the block whose core starts at `next_core` and ends its window
    /// at output sample `last`, keep the core, and drop the input no later block needs.
    fn filter_block(&mut self, last: usize) {
        let (core, factor) = (self.next_core, self.factor);
        let first = core.saturating_sub(DECIMATE_MARGIN);
        let from = first * factor - self.buffer_start;
        let to = (last * factor).min(self.received) - self.buffer_start;
        let smooth = sosfiltfilt(&self.sos, &self.buffer[from..to]);
        self.out.extend(
            smooth
                .into_iter()
                .step_by(factor)
                .skip(core - first)
                .take(self.block.min(last - core)),
        );
        self.next_core = core + self.block;
        let keep_from = (self.next_core - DECIMATE_MARGIN) * factor;
        let drop = keep_from
            .saturating_sub(self.buffer_start)
            .min(self.buffer.len());
        self.buffer.drain(..drop);
        self.buffer_start += drop;
        self.ready_at = (self.next_core + self.block + DECIMATE_MARGIN).saturating_mul(factor);
    }
}

/// Median of a slice (NaN-free input expected); 0 for an empty slice.
pub fn median(values: &[f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

/// Quantile q in [0, 1] by sorting (nearest rank).
pub fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let mut v = values.to_vec();
    v.sort_by(|a, b| a.total_cmp(b));
    let idx = ((v.len() - 1) as f64 * q.clamp(0.0, 1.0)).round() as usize;
    v[idx]
}

/// Remove mains interference at `mains_hz` by subtracting a fitted sinusoid.
///
/// A notch filter rings after every sharp R peak; instead, each one-second Hann window gets the
/// least-squares amplitude and phase of a pure `mains_hz` sinusoid, and the windows are
/// overlap-added (50 % overlap, so the Hann weights sum to one). What is subtracted is a slowly
/// modulated sinusoid, which cannot ring on a QRS complex. Does nothing when the rate cannot carry
/// the frequency.
pub fn remove_mains(signal: &[f64], rate_hz: f64, mains_hz: f64) -> Vec<f64> {
    let n = signal.len();
    if n == 0 || mains_hz * 2.2 >= rate_hz {
        return signal.to_vec();
    }
    let window = (rate_hz.round() as usize).max(8) & !1;
    let hop = window / 2;
    let w = 2.0 * std::f64::consts::PI * mains_hz / rate_hz;
    let (cos, sin): (Vec<f64>, Vec<f64>) = (0..n)
        .map(|i| ((w * i as f64).cos(), (w * i as f64).sin()))
        .unzip();
    let hann: Vec<f64> = (0..window)
        .map(|k| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * k as f64 / window as f64).cos())
        .collect();
    let mut estimate = vec![0.0; n];
    let mut start: isize = -(hop as isize);
    while start < n as isize {
        let (mut scc, mut sss, mut scs, mut sxc, mut sxs) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let lo = start.max(0) as usize;
        let hi = ((start + window as isize) as usize).min(n);
        for i in lo..hi {
            let h = hann[(i as isize - start) as usize];
            let (c, s) = (cos[i], sin[i]);
            scc += h * c * c;
            sss += h * s * s;
            scs += h * c * s;
            sxc += h * signal[i] * c;
            sxs += h * signal[i] * s;
        }
        let det = scc * sss - scs * scs;
        if det.abs() > 1e-12 {
            let a = (sxc * sss - sxs * scs) / det;
            let b = (sxs * scc - sxc * scs) / det;
            for i in lo..hi {
                estimate[i] += hann[(i as isize - start) as usize] * (a * cos[i] + b * sin[i]);
            }
        }
        start += hop as isize;
    }
    signal.iter().zip(&estimate).map(|(x, e)| x - e).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// [`decimate`] with `block` output samples a block, fed `piece` samples at a time.
    fn decimate_in_blocks(
        x: &[f64],
        factor: usize,
        rate: f64,
        block: usize,
        piece: usize,
    ) -> Vec<f64> {
        let mut decimator = Decimator::with_block(factor, rate, block);
        for p in x.chunks(piece) {
            decimator.push(p);
        }
        decimator.finish()
    }

    #[test]
    fn decimating_in_blocks_equals_one_pass() {
        // 20 blocks of 1000 output samples (and a short last one) against one pass.
        let rate = 2048.0;
        let x: Vec<f64> = (0..20_500 * 8 + 3)
            .map(|i| {
                let t = i as f64 / rate;
                (2.0 * std::f64::consts::PI * 3.0 * t).sin()
                    + 0.3 * (2.0 * std::f64::consts::PI * 170.0 * t).sin()
                    + 0.1 * ((i * 7919) % 101) as f64 / 101.0
            })
            .collect();
        let sos = butterworth(4, 0.4 * rate / 8.0, rate, Pass::Low);
        let whole: Vec<f64> = sosfiltfilt(&sos, &x).into_iter().step_by(8).collect();
        let blocks = decimate_in_blocks(&x, 8, rate, 1000, x.len());
        assert_eq!(whole.len(), x.len().div_ceil(8));
        assert_eq!(blocks.len(), whole.len());
        let worst = whole
            .iter()
            .zip(&blocks)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "worst difference {worst}");
    }

    #[test]
    fn decimating_as_samples_arrive_equals_decimating_at_once() {
        let rate = 2048.0;
        let x: Vec<f64> = (0..12_345 * 4 + 1)
            .map(|i| (i as f64 * 0.013).sin() + 0.2 * ((i * 7919) % 97) as f64 / 97.0)
            .collect();
        for block in [600, 2000, 100_000] {
            let at_once = decimate_in_blocks(&x, 4, rate, block, x.len());
            for piece in [1, 7, 1000, 4096] {
                let arriving = decimate_in_blocks(&x, 4, rate, block, piece);
                assert_eq!(arriving, at_once, "block {block}, pieces of {piece}");
            }
        }
        // Lengths around the one-pass limit and around block ends.
        for len in [
            1,
            7,
            2000,
            4 * (600 + 256),
            4 * (600 + 256) + 1,
            4 * 1200 - 1,
            4 * 1200 + 3,
        ] {
            let y = &x[..len];
            let at_once = decimate_in_blocks(y, 4, rate, 600, len);
            assert_eq!(at_once.len(), len.div_ceil(4), "length {len}");
            assert_eq!(
                decimate_in_blocks(y, 4, rate, 600, 13),
                at_once,
                "length {len}"
            );
        }
        assert_eq!(
            decimate_in_blocks(&x[..10], 1, rate, 600, 3),
            x[..10].to_vec()
        );
    }

    fn gain_at(sos: &[Section], freq: f64, rate: f64) -> f64 {
        let w = 2.0 * PI * freq / rate;
        let mut g = 1.0;
        for s in sos {
            // Evaluate |B(e^jw)| / |A(e^jw)|.
            let eval = |c: &[f64; 3]| {
                let re = c[0] + c[1] * w.cos() + c[2] * (2.0 * w).cos();
                let im = -c[1] * w.sin() - c[2] * (2.0 * w).sin();
                (re * re + im * im).sqrt()
            };
            g *= eval(&s.b) / eval(&s.a);
        }
        g
    }

    #[test]
    fn butterworth_is_3db_at_cutoff_and_flat_in_band() {
        for order in [1, 2, 3, 4, 5] {
            let lp = butterworth(order, 40.0, 2048.0, Pass::Low);
            assert!((gain_at(&lp, 40.0, 2048.0) - 0.5f64.sqrt()).abs() < 1e-9);
            assert!((gain_at(&lp, 0.0, 2048.0) - 1.0).abs() < 1e-12);
            let hp = butterworth(order, 0.5, 2048.0, Pass::High);
            assert!((gain_at(&hp, 0.5, 2048.0) - 0.5f64.sqrt()).abs() < 1e-6);
            assert!((gain_at(&hp, 50.0, 2048.0) - 1.0).abs() < 1e-3);
        }
        let lp4 = butterworth(4, 40.0, 2048.0, Pass::Low);
        // 4th order: -80 dB/decade, so about 1e-4 at 400 Hz.
        assert!(gain_at(&lp4, 400.0, 2048.0) < 2e-4);
    }

    #[test]
    fn filtfilt_passes_constants_and_keeps_phase() {
        let sos = butterworth(4, 40.0, 2048.0, Pass::Low);
        let flat = vec![3.5; 500];
        let out = sosfiltfilt(&sos, &flat);
        assert!(out.iter().all(|v| (v - 3.5).abs() < 1e-9));
        // A 5 Hz sine keeps its phase through a 40 Hz zero-phase low-pass.
        let sine: Vec<f64> = (0..4096)
            .map(|i| (2.0 * PI * 5.0 * i as f64 / 2048.0).sin())
            .collect();
        let out = sosfiltfilt(&sos, &sine);
        for i in 500..3500 {
            assert!((out[i] - sine[i]).abs() < 1e-3, "sample {i}");
        }
        // The high-pass removes an offset entirely.
        let hp = bandpass(2, 0.5, 40.0, 2048.0);
        let offset: Vec<f64> = sine.iter().map(|v| v + 100.0).collect();
        let out = sosfiltfilt(&hp, &offset);
        let mean = out[1000..3000].iter().sum::<f64>() / 2000.0;
        assert!(mean.abs() < 0.05, "mean {mean}");
    }

    #[test]
    fn mains_removal_kills_hum_without_ringing_on_spikes() {
        let rate = 500.0;
        let n = 5000;
        // Spikes every 0.8 s (R-peak like) plus 50 Hz hum of amplitude 0.3.
        let clean: Vec<f64> = (0..n)
            .map(|i| if i % 400 == 200 { 1.0 } else { 0.0 })
            .collect();
        let hum: Vec<f64> = clean
            .iter()
            .enumerate()
            .map(|(i, c)| c + 0.3 * (2.0 * PI * 50.0 * i as f64 / rate + 0.7).sin())
            .collect();
        let out = remove_mains(&hum, rate, 50.0);
        let worst = out
            .iter()
            .zip(&clean)
            .skip(500)
            .take(4000)
            .map(|(o, c)| (o - c).abs())
            .fold(0.0, f64::max);
        // The hum was 0.3; what is left (mostly the spikes' own 50 Hz content) is far smaller.
        assert!(worst < 0.02, "residual {worst}");
        // A spike keeps its height.
        assert!((out[1000] - 1.0).abs() < 0.05, "{}", out[1000]);
    }

    #[test]
    fn moving_average_and_median() {
        let v = [1.0, 2.0, 3.0, 4.0, 5.0];
        let m = moving_average(&v, 3);
        assert_eq!(m, vec![1.5, 2.0, 3.0, 4.0, 4.5]);
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
    }
}
