//! EDF, EDF+ and BDF files (Kemp et al. 1992; Kemp and Olivan 2003; BioSemi's 24-bit BDF).
//!
//! A 256-byte fixed header, 256 bytes per signal, then data records each holding
//! `samples per record` samples of every signal in turn (16-bit little-endian for EDF, 24-bit
//! for BDF). EDF+ "EDF Annotations" signals become Tag events.

use crate::capture::{Capture, Channel, Event, EventKind, Role};
use crate::error::SignalError;
use crate::options::ReadOptions;
use std::path::Path;

struct SignalHeader {
    label: String,
    unit: String,
    physical: (f64, f64),
    digital: (f64, f64),
    samples_per_record: usize,
}

pub fn read(path: &Path, options: &ReadOptions) -> Result<Capture, SignalError> {
    let bytes = std::fs::read(path).map_err(|source| SignalError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&bytes, path, options)
}

/// Parse EDF/EDF+/BDF bytes; `path` names the source in errors. Public for the fuzz targets.
pub fn parse(bytes: &[u8], path: &Path, options: &ReadOptions) -> Result<Capture, SignalError> {
    let bad = |offset: usize, message: String| SignalError::Binary {
        path: path.to_path_buf(),
        offset: offset as u64,
        message,
    };
    if bytes.len() < 256 {
        return Err(bad(
            0,
            format!(
                "{} bytes: shorter than the 256-byte EDF header",
                bytes.len()
            ),
        ));
    }
    let bdf = bytes[0] == 0xFF && &bytes[1..8] == b"BIOSEMI";
    if !bdf && &bytes[0..8] != b"0       " {
        return Err(bad(
            0,
            "version field is neither '0' (EDF) nor 0xFF BIOSEMI (BDF)".into(),
        ));
    }
    let text = |at: usize, len: usize| {
        String::from_utf8_lossy(&bytes[at..at + len])
            .trim()
            .to_string()
    };
    let number = |at: usize, len: usize, what: &str| -> Result<f64, SignalError> {
        let t = text(at, len);
        t.parse::<f64>()
            .map_err(|_| bad(at, format!("{what} '{t}' is not a number")))
    };
    let header_bytes = number(184, 8, "header size")? as usize;
    let records = number(236, 8, "number of data records")?;
    let record_s = number(244, 8, "data record duration")?;
    let ns = number(252, 4, "number of signals")? as usize;
    // Numbers like "9e99" fit the 4-byte field: the expected size must not overflow.
    let expected_header = ns.checked_add(1).and_then(|n| n.checked_mul(256));
    if ns == 0 || expected_header != Some(header_bytes) {
        return Err(bad(
            184,
            format!(
                "header size {header_bytes} does not match {ns} signals (expected {})",
                expected_header.map_or("more than fits in memory".into(), |n| n.to_string())
            ),
        ));
    }
    if bytes.len() < header_bytes {
        return Err(bad(
            bytes.len(),
            format!("file ends inside the signal headers ({header_bytes} bytes expected)"),
        ));
    }
    if !(record_s.is_finite() && record_s > 0.0) {
        return Err(bad(
            244,
            format!("data record duration {record_s} must be positive"),
        ));
    }
    // Per-signal fields are stored field by field: all labels, then all transducers, ...
    let field = |offset: usize, width: usize, i: usize| 256 + offset * ns + i * width;
    let mut signals = Vec::with_capacity(ns);
    for i in 0..ns {
        let label = text(field(0, 16, i), 16);
        let unit = text(field(96, 8, i), 8);
        let pmin = number(field(104, 8, i), 8, "physical minimum")?;
        let pmax = number(field(112, 8, i), 8, "physical maximum")?;
        let dmin = number(field(120, 8, i), 8, "digital minimum")?;
        let dmax = number(field(128, 8, i), 8, "digital maximum")?;
        let spr = number(field(216, 8, i), 8, "samples per record")? as usize;
        if dmax <= dmin {
            return Err(bad(
                field(120, 8, i),
                format!("signal '{label}': digital maximum {dmax} is not above minimum {dmin}"),
            ));
        }
        signals.push(SignalHeader {
            label,
            unit,
            physical: (pmin, pmax),
            digital: (dmin, dmax),
            samples_per_record: spr,
        });
    }
    let width = if bdf { 3 } else { 2 };
    let record_len = signals
        .iter()
        .try_fold(0usize, |sum, s| {
            s.samples_per_record.checked_mul(width)?.checked_add(sum)
        })
        .ok_or_else(|| {
            bad(
                field(216, 8, 0),
                "samples per record add up to more than fits in memory".into(),
            )
        })?;
    if record_len == 0 {
        return Err(bad(256, "signals hold no samples per record".into()));
    }
    let available = (bytes.len() - header_bytes) / record_len;
    // -1 records means "unknown" (still recording); otherwise the file must hold them all.
    let n_records = if records < 0.0 {
        available
    } else {
        records as usize
    };
    if available < n_records {
        return Err(bad(
            header_bytes + available * record_len,
            format!("header declares {n_records} data records but the file holds {available}: truncated"),
        ));
    }
    let mut samples: Vec<Vec<f64>> = signals
        .iter()
        .map(|s| Vec::with_capacity(s.samples_per_record * n_records))
        .collect();
    let mut events = Vec::new();
    let mut pos = header_bytes;
    for _ in 0..n_records {
        for (s, out) in signals.iter().zip(samples.iter_mut()) {
            let len = s.samples_per_record * width;
            let chunk = &bytes[pos..pos + len];
            if s.label == "EDF Annotations" || s.label == "BDF Annotations" {
                events.extend(parse_annotations(chunk));
            } else {
                let (pmin, pmax) = s.physical;
                let (dmin, dmax) = s.digital;
                let gain = (pmax - pmin) / (dmax - dmin);
                for raw in chunk.chunks_exact(width) {
                    let digital = if bdf {
                        (((raw[2] as i32) << 24 | (raw[1] as i32) << 16 | (raw[0] as i32) << 8)
                            >> 8) as f64
                    } else {
                        i16::from_le_bytes([raw[0], raw[1]]) as f64
                    };
                    out.push((digital - dmin) * gain + pmin);
                }
            }
            pos += len;
        }
    }
    let channels = signals
        .into_iter()
        .zip(samples)
        .filter(|(s, _)| !s.label.ends_with("Annotations"))
        .map(|(s, mut data)| {
            let role = options
                .role_for(&s.label)
                .unwrap_or_else(|| role_from_label(&s.label));
            let mut unit = s.unit.clone();
            if role == Role::Ekg {
                let scale = match s.unit.to_ascii_lowercase().as_str() {
                    "mv" => 1000.0,
                    "v" => 1e6,
                    _ => 1.0,
                };
                data.iter_mut().for_each(|v| *v *= scale);
                unit = "uV".into();
            }
            Channel {
                name: s.label,
                role,
                unit,
                rate_hz: s.samples_per_record as f64 / record_s,
                start_s: 0.0,
                samples: data,
            }
        })
        .collect();
    Ok(Capture {
        source: path.to_path_buf(),
        format: if bdf { "bdf" } else { "edf" }.into(),
        channels,
        events,
    })
}

/// Time-stamped annotation lists: "+onset[\x15duration]\x14text\x14...\x00". The first, empty
/// text of each record is its time keeping and is skipped.
fn parse_annotations(chunk: &[u8]) -> Vec<Event> {
    let mut out = Vec::new();
    for tal in chunk.split(|&b| b == 0).filter(|t| !t.is_empty()) {
        let parts: Vec<&[u8]> = tal.split(|&b| b == 0x14).collect();
        let Some(head) = parts.first() else { continue };
        let onset = head.split(|&b| b == 0x15).next().unwrap_or(&[]);
        let Some(time_s) = std::str::from_utf8(onset)
            .ok()
            .and_then(|t| t.trim_start_matches('+').parse::<f64>().ok())
        else {
            continue;
        };
        for text in parts.iter().skip(1).filter(|t| !t.is_empty()) {
            let label = String::from_utf8_lossy(text).to_string();
            let lower = label.to_ascii_lowercase();
            let kind = if lower.contains("exercise start") {
                EventKind::ExerciseStart
            } else if lower.contains("exercise end") {
                EventKind::ExerciseEnd
            } else {
                EventKind::Tag
            };
            out.push(Event {
                time_s,
                kind,
                label,
            });
        }
    }
    out
}

fn role_from_label(label: &str) -> Role {
    let l = label.to_ascii_lowercase();
    if l.contains("ecg") || l.contains("ekg") {
        Role::Ekg
    } else if l.contains("resp") || l.contains("thor") || l.contains("abdo") {
        Role::Resp
    } else if l.contains("eda") || l.contains("gsr") {
        Role::Gsr
    } else if l.contains("temp") {
        Role::Temp
    } else if l.contains("pleth") || l.contains("ppg") || l.contains("bvp") {
        Role::Bvp
    } else {
        Role::Other
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A tiny EDF+ file: one ECG signal in mV at 4 Hz (2 records of 1 s) and an annotation signal.
    pub(crate) fn tiny_edf() -> Vec<u8> {
        let pad = |s: &str, n: usize| format!("{s:<n$}");
        let ns = 2;
        let mut h = String::new();
        h += &pad("0", 8);
        h += &pad("X X X X", 80);
        h += &pad("Startdate 01-JAN-2026 X X X", 80);
        h += "01.01.26";
        h += "00.00.00";
        h += &pad(&(256 * (ns + 1)).to_string(), 8);
        h += &pad("EDF+C", 44);
        h += &pad("2", 8);
        h += &pad("1", 8);
        h += &pad(&ns.to_string(), 4);
        for s in ["ECG I", "EDF Annotations"] {
            h += &pad(s, 16);
        }
        h += &pad("", 80 * ns);
        h += &pad("mV", 8);
        h += &pad("", 8);
        for v in ["-1", "-1"] {
            h += &pad(v, 8);
        }
        for v in ["1", "1"] {
            h += &pad(v, 8);
        }
        for v in ["-32768", "-32768"] {
            h += &pad(v, 8);
        }
        for v in ["32767", "32767"] {
            h += &pad(v, 8);
        }
        h += &pad("", 80 * ns);
        for v in ["4", "32"] {
            h += &pad(v, 8);
        }
        h += &pad("", 32 * ns);
        let mut bytes = h.into_bytes();
        for record in 0..2 {
            for v in [0i16, 32767, -32768, 0] {
                bytes.extend(v.to_le_bytes());
            }
            let mut tal = format!("+{record}\x14\x14").into_bytes();
            if record == 1 {
                tal.extend(b"\x00+1.5\x14exercise start\x14");
            }
            tal.resize(64, 0);
            bytes.extend(tal);
        }
        bytes
    }

    #[test]
    fn reads_edf_plus() {
        let cap = parse(&tiny_edf(), Path::new("t.edf"), &ReadOptions::default()).unwrap();
        assert_eq!(cap.channels.len(), 1);
        let c = &cap.channels[0];
        assert_eq!((c.role, c.rate_hz, c.samples.len()), (Role::Ekg, 4.0, 8));
        assert!((c.samples[1] - 1000.0).abs() < 0.05 && (c.samples[2] + 1000.0).abs() < 0.05);
        assert_eq!(cap.event(EventKind::ExerciseStart).unwrap().time_s, 1.5);
    }

    #[test]
    fn bad_headers_name_the_offset() {
        let mut b = tiny_edf();
        b[0] = b'9';
        let e = parse(&b, Path::new("t.edf"), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("t.edf: byte offset 0"), "{e}");
        let mut b = tiny_edf();
        b[252..256].copy_from_slice(b"x   ");
        let e = parse(&b, Path::new("t.edf"), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("byte offset 252"), "{e}");
        let mut b = tiny_edf();
        b.truncate(b.len() - 5);
        let e = parse(&b, Path::new("t.edf"), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("truncated"), "{e}");
        let e = parse(&b[..100], Path::new("t.edf"), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("256-byte"), "{e}");
    }
}
