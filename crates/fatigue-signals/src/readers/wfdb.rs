//! PhysioNet WFDB records: the `.hea` header, `.dat` signal files in formats 212, 16 and 80,
//! and MIT-format annotation files (`.atr`).
//!
//! Format reference: the WFDB Programmer's Guide, "header(5)", "signal(5)" and "annot(5)".

use crate::capture::{Capture, Channel, Role};
use crate::error::SignalError;
use crate::options::ReadOptions;
use std::path::Path;

/// One signal line of a header.
#[derive(Debug, Clone)]
struct SignalSpec {
    file: String,
    format: u32,
    gain: f64,
    baseline: f64,
    units: String,
    description: String,
    line: usize,
}

/// Read a record by the path of its `.hea` file.
pub fn read(header_path: &Path, options: &ReadOptions) -> Result<Capture, SignalError> {
    let text = std::fs::read_to_string(header_path).map_err(|source| SignalError::Io {
        path: header_path.to_path_buf(),
        source,
    })?;
    let parse_err = |line: usize, message: String| SignalError::Parse {
        path: header_path.to_path_buf(),
        line,
        message,
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
    let (record_line, record) = lines
        .next()
        .ok_or_else(|| parse_err(1, "empty header: no record line".into()))?;
    let fields: Vec<&str> = record.split_whitespace().collect();
    if fields.len() < 2 {
        return Err(parse_err(
            record_line,
            "record line needs at least a name and a signal count".into(),
        ));
    }
    if fields[0].contains('/') {
        return Err(parse_err(
            record_line,
            "multi-segment records are not supported".into(),
        ));
    }
    let nsig: usize = fields[1].parse().map_err(|_| {
        parse_err(
            record_line,
            format!("signal count '{}' is not a number", fields[1]),
        )
    })?;
    // "250/360(0)": the sampling frequency is what comes before any '/' or '('.
    let rate_hz: f64 = match fields.get(2) {
        Some(f) => {
            let head = f.split(['/', '(']).next().unwrap_or("");
            head.parse().map_err(|_| {
                parse_err(
                    record_line,
                    format!("sampling frequency '{f}' is not a number"),
                )
            })?
        }
        None => 250.0,
    };
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(parse_err(
            record_line,
            format!("sampling frequency {rate_hz} must be positive"),
        ));
    }
    let declared_len: Option<usize> =
        match fields.get(3) {
            Some(f) => Some(f.parse().map_err(|_| {
                parse_err(record_line, format!("sample count '{f}' is not a number"))
            })?),
            None => None,
        };
    // The count is only a claim until that many signal lines are read: reserve no more than
    // the header has lines.
    let mut specs = Vec::with_capacity(nsig.min(text.lines().count()));
    for _ in 0..nsig {
        let (line, l) = lines.next().ok_or_else(|| {
            parse_err(
                record_line,
                format!(
                    "header declares {nsig} signals but has {} signal lines",
                    specs.len()
                ),
            )
        })?;
        specs.push(parse_signal_line(l, line).map_err(|m| parse_err(line, m))?);
    }
    if nsig == 0 {
        return Err(parse_err(record_line, "record has no signals".into()));
    }
    let dir = header_path.parent().unwrap_or(Path::new("."));
    let mut channels: Vec<Channel> = Vec::with_capacity(nsig);
    // Signals stored in the same file are interleaved, sample by sample.
    let mut done = vec![false; nsig];
    for first in 0..nsig {
        if done[first] {
            continue;
        }
        let group: Vec<usize> = (first..nsig)
            .filter(|&j| specs[j].file == specs[first].file)
            .collect();
        for &j in &group {
            done[j] = true;
            if specs[j].format != specs[first].format {
                return Err(parse_err(
                    specs[j].line,
                    format!(
                        "signals in '{}' mix formats {} and {}",
                        specs[j].file, specs[first].format, specs[j].format
                    ),
                ));
            }
        }
        let dat_path = dir.join(&specs[first].file);
        let bytes = std::fs::read(&dat_path).map_err(|source| SignalError::Io {
            path: dat_path.clone(),
            source,
        })?;
        let raw = decode(&bytes, specs[first].format, group.len(), &dat_path)?;
        let frames = raw.len() / group.len();
        if let Some(expected) = declared_len {
            if frames < expected {
                return Err(SignalError::Invalid {
                    path: dat_path.clone(),
                    message: format!(
                        "holds {frames} samples per signal but {} (line {record_line}) declares {expected}: file is short",
                        header_path.display()
                    ),
                });
            }
        }
        let frames = declared_len.unwrap_or(frames).min(frames);
        if frames == 0 {
            return Err(SignalError::Invalid {
                path: dat_path,
                message: "no samples".into(),
            });
        }
        for (k, &j) in group.iter().enumerate() {
            let spec = &specs[j];
            let role = options
                .role_for(&spec.description)
                .unwrap_or_else(|| role_from_description(&spec.description));
            // Physical value = (adu - baseline) / gain; EKG goes to microvolts.
            let to_unit = match (role, spec.units.to_ascii_lowercase().as_str()) {
                (Role::Ekg, "mv") => 1000.0,
                (Role::Ekg, "v") => 1e6,
                _ => 1.0,
            };
            let unit = if role == Role::Ekg && to_unit != 1.0 {
                "uV".to_string()
            } else {
                spec.units.clone()
            };
            let samples = (0..frames)
                .map(|f| (raw[f * group.len() + k] as f64 - spec.baseline) / spec.gain * to_unit)
                .collect();
            channels.push(Channel {
                name: spec.description.clone(),
                role,
                unit,
                rate_hz,
                start_s: 0.0,
                samples,
            });
        }
    }
    // Restore header order (groups may have been read out of order).
    let order: Vec<String> = specs.iter().map(|s| s.description.clone()).collect();
    channels.sort_by_key(|c| {
        order
            .iter()
            .position(|n| n == &c.name)
            .unwrap_or(usize::MAX)
    });
    Ok(Capture {
        source: header_path.to_path_buf(),
        format: "wfdb".into(),
        channels,
        events: Vec::new(),
    })
}

/// Parse "100.dat 212 200(0)/mV 11 1024 995 -22131 0 MLII".
fn parse_signal_line(line: &str, number: usize) -> Result<SignalSpec, String> {
    let f: Vec<&str> = line.split_whitespace().collect();
    if f.len() < 2 {
        return Err("signal line needs at least a file name and a format".into());
    }
    let format_field = f[1];
    let format: u32 = format_field
        .split(['x', ':', '+'])
        .next()
        .unwrap_or("")
        .parse()
        .map_err(|_| format!("format '{format_field}' is not a number"))?;
    if format_field.contains('x') || format_field.contains(':') {
        return Err(format!(
            "format '{format_field}': multiplexed or skewed signals are not supported"
        ));
    }
    if format_field.contains('+') {
        return Err(format!(
            "format '{format_field}': byte offsets are not supported"
        ));
    }
    if !matches!(format, 212 | 16 | 80) {
        return Err(format!(
            "signal format {format} is not supported (212, 16 and 80 are)"
        ));
    }
    let mut gain: f64 = 200.0;
    let mut baseline: Option<f64> = None;
    let mut units = "mV".to_string();
    if let Some(g) = f.get(2) {
        let (g, unit_part) = match g.split_once('/') {
            Some((a, u)) => (a, Some(u)),
            None => (*g, None),
        };
        if let Some(u) = unit_part {
            units = u.to_string();
        }
        let (g, base_part) = match g.split_once('(') {
            Some((a, b)) => (a, Some(b.trim_end_matches(')'))),
            None => (g, None),
        };
        gain = g
            .parse()
            .map_err(|_| format!("gain '{g}' is not a number"))?;
        if gain == 0.0 {
            gain = 200.0; // WFDB: a zero gain means "uncalibrated, use the default".
        }
        if let Some(b) = base_part {
            baseline = Some(
                b.parse()
                    .map_err(|_| format!("baseline '{b}' is not a number"))?,
            );
        }
    }
    if !gain.is_finite() || gain < 0.0 {
        return Err(format!("gain {gain} must be positive"));
    }
    // The baseline defaults to the ADC zero (field 5).
    let adc_zero: f64 = match f.get(4) {
        Some(z) => z
            .parse()
            .map_err(|_| format!("ADC zero '{z}' is not a number"))?,
        None => 0.0,
    };
    let description = if f.len() > 8 {
        f[8..].join(" ")
    } else {
        format!("signal {}", f[0])
    };
    Ok(SignalSpec {
        file: f[0].to_string(),
        format,
        gain,
        baseline: baseline.unwrap_or(adc_zero),
        units,
        description,
        line: number,
    })
}

/// Decode interleaved samples; a trailing partial frame is dropped.
fn decode(bytes: &[u8], format: u32, nsig: usize, path: &Path) -> Result<Vec<i32>, SignalError> {
    let mut out = match format {
        // Two 12-bit two's-complement samples in three bytes.
        212 => {
            let mut out = Vec::with_capacity(bytes.len() / 3 * 2);
            for chunk in bytes.chunks_exact(3) {
                let s0 = chunk[0] as i32 | ((chunk[1] as i32 & 0x0F) << 8);
                let s1 = chunk[2] as i32 | ((chunk[1] as i32 & 0xF0) << 4);
                out.push(sign_extend_12(s0));
                out.push(sign_extend_12(s1));
            }
            out
        }
        16 => bytes
            .chunks_exact(2)
            .map(|c| i16::from_le_bytes([c[0], c[1]]) as i32)
            .collect(),
        // 8-bit offset binary.
        80 => bytes.iter().map(|&b| b as i32 - 128).collect(),
        other => {
            return Err(SignalError::Invalid {
                path: path.to_path_buf(),
                message: format!("unsupported format {other}"),
            })
        }
    };
    out.truncate(out.len() / nsig * nsig);
    Ok(out)
}

fn sign_extend_12(v: i32) -> i32 {
    if v & 0x800 != 0 {
        v - 0x1000
    } else {
        v
    }
}

/// EKG lead names and other channel descriptions to roles.
fn role_from_description(description: &str) -> Role {
    let d = description.to_ascii_uppercase();
    let leads = [
        "I", "II", "III", "AVR", "AVL", "AVF", "V1", "V2", "V3", "V4", "V5", "V6", "MLI", "MLII",
        "MLIII", "ML", "V",
    ];
    if d.contains("ECG") || d.contains("EKG") || leads.contains(&d.as_str()) || d.starts_with("ML")
    {
        Role::Ekg
    } else if d.contains("PLETH") || d.contains("PPG") || d.contains("BVP") {
        Role::Bvp
    } else if d.contains("RESP") {
        Role::Resp
    } else if d.contains("EDA") || d.contains("GSR") {
        Role::Gsr
    } else if d.contains("TEMP") {
        Role::Temp
    } else {
        Role::Other
    }
}

/// One annotation: sample number and its MIT code.
#[derive(Debug, Clone, PartialEq)]
pub struct Annotation {
    pub sample: u64,
    pub code: u8,
    pub aux: Option<String>,
}

/// Beat codes (ecgcodes.h): N L R B A a J S V r F e j n E / f Q ?
const BEAT_CODES: [u8; 19] = [
    1, 2, 3, 25, 8, 4, 7, 9, 5, 41, 6, 34, 11, 35, 10, 12, 38, 13, 30,
];

/// Mnemonics for codes 0..=41, as in ecgcodes.h.
const SYMBOLS: [&str; 42] = [
    " ", "N", "L", "R", "a", "V", "F", "J", "A", "S", "E", "j", "/", "Q", "~", " ", "|", " ", "s",
    "T", "*", "D", "\"", "=", "p", "B", "^", "t", "+", "u", "?", "!", "[", "]", "e", "n", "@", "x",
    "f", "(", ")", "r",
];

impl Annotation {
    /// True for QRS (beat) annotations; false for rhythm, noise, comments and the like.
    pub fn is_beat(&self) -> bool {
        BEAT_CODES.contains(&self.code)
    }
    pub fn symbol(&self) -> &'static str {
        SYMBOLS.get(self.code as usize).copied().unwrap_or(" ")
    }
}

/// Read a MIT-format annotation file (`.atr`).
pub fn read_annotations(path: &Path) -> Result<Vec<Annotation>, SignalError> {
    let bytes = std::fs::read(path).map_err(|source| SignalError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_annotations(&bytes, path)
}

/// Parse MIT-format annotation bytes; `path` names the source in errors.
pub fn parse_annotations(bytes: &[u8], path: &Path) -> Result<Vec<Annotation>, SignalError> {
    let corrupt = |offset: usize, message: String| SignalError::Binary {
        path: path.to_path_buf(),
        offset: offset as u64,
        message,
    };
    let mut out: Vec<Annotation> = Vec::new();
    let mut time: u64 = 0;
    let mut pos = 0;
    let mut ended = false;
    while pos + 2 <= bytes.len() {
        let word = u16::from_le_bytes([bytes[pos], bytes[pos + 1]]);
        let at = pos;
        pos += 2;
        let code = (word >> 10) as u8;
        let value = (word & 0x3FF) as usize;
        match code {
            0 if value == 0 => {
                ended = true;
                break;
            }
            // SKIP: a 32-bit interval follows, high 16 bits first (PDP-11 order).
            59 => {
                if pos + 4 > bytes.len() {
                    return Err(corrupt(at, "SKIP annotation truncated".into()));
                }
                let hi = u16::from_le_bytes([bytes[pos], bytes[pos + 1]]) as u32;
                let lo = u16::from_le_bytes([bytes[pos + 2], bytes[pos + 3]]) as u32;
                pos += 4;
                let interval = ((hi << 16) | lo) as i32;
                if interval < 0 && (-(interval as i64)) as u64 > time {
                    return Err(corrupt(
                        at,
                        format!("SKIP of {interval} samples goes before the record start"),
                    ));
                }
                time = (time as i64 + interval as i64) as u64;
            }
            // NUM, SUB, CHN: modifiers of the previous annotation; no time change.
            60..=62 => {}
            // AUX: `value` bytes of text, padded to an even length.
            63 => {
                let len = value;
                let padded = len + (len & 1);
                if pos + padded > bytes.len() {
                    return Err(corrupt(
                        at,
                        format!("AUX string of {len} bytes runs past the end of the file"),
                    ));
                }
                let text = String::from_utf8_lossy(&bytes[pos..pos + len])
                    .trim_end_matches('\0')
                    .to_string();
                pos += padded;
                match out.last_mut() {
                    Some(last) => last.aux = Some(text),
                    None => return Err(corrupt(at, "AUX string before any annotation".into())),
                }
            }
            1..=49 => {
                time += value as u64;
                out.push(Annotation {
                    sample: time,
                    code,
                    aux: None,
                });
            }
            other => {
                return Err(corrupt(
                    at,
                    format!("annotation code {other} is not a valid MIT code"),
                ))
            }
        }
    }
    if !ended && pos != bytes.len() {
        return Err(corrupt(pos, "file ends inside an annotation word".into()));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!(
            "fatigue-signals-wfdb-{name}-{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn reads_format_16_and_212() {
        let dir = temp_dir("ok");
        std::fs::write(
            dir.join("r.hea"),
            "r 2 100 3\nr.dat 16 200(10)/mV 16 0 0 0 0 MLII\nr.dat 16 100/mV 16 0 0 0 0 V5\n",
        )
        .unwrap();
        let samples: [i16; 6] = [210, 100, 10, -100, 410, 0];
        let bytes: Vec<u8> = samples.iter().flat_map(|s| s.to_le_bytes()).collect();
        std::fs::write(dir.join("r.dat"), bytes).unwrap();
        let cap = read(&dir.join("r.hea"), &ReadOptions::default()).unwrap();
        assert_eq!(cap.channels.len(), 2);
        assert_eq!(cap.channels[0].samples, vec![1000.0, 0.0, 2000.0]);
        assert_eq!(cap.channels[1].samples, vec![1000.0, -1000.0, 0.0]);
        assert_eq!(cap.channels[0].role, Role::Ekg);
        // 212: samples 1, -1 packed in three bytes.
        std::fs::write(
            dir.join("s.hea"),
            "s 2 360 1\ns.dat 212 200 11 0 0 0 0 MLII\ns.dat 212 200 11 0 0 0 0 V5\n",
        )
        .unwrap();
        std::fs::write(dir.join("s.dat"), [0x01, 0xF0, 0xFF]).unwrap();
        let cap = read(&dir.join("s.hea"), &ReadOptions::default()).unwrap();
        assert_eq!(cap.channels[0].samples, vec![5.0]);
        assert_eq!(cap.channels[1].samples, vec![-5.0]);
    }

    #[test]
    fn short_or_missing_dat_names_the_file() {
        let dir = temp_dir("short");
        std::fs::write(
            dir.join("r.hea"),
            "r 1 100 50\nr.dat 16 200 16 0 0 0 0 ECG\n",
        )
        .unwrap();
        let err = read(&dir.join("r.hea"), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("r.dat"), "{err}");
        std::fs::write(dir.join("r.dat"), [0u8; 20]).unwrap();
        let err = read(&dir.join("r.hea"), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("r.dat") && err.contains("short") && err.contains("line 1"),
            "{err}"
        );
        std::fs::write(
            dir.join("bad.hea"),
            "bad 1 abc 5\nr.dat 16 200 16 0 0 0 0 ECG\n",
        )
        .unwrap();
        let err = read(&dir.join("bad.hea"), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("bad.hea:1:"), "{err}");
        std::fs::write(
            dir.join("fmt.hea"),
            "# c\nfmt 1 100 5\nr.dat 311 200 16 0 0 0 0 ECG\n",
        )
        .unwrap();
        let err = read(&dir.join("fmt.hea"), &ReadOptions::default())
            .unwrap_err()
            .to_string();
        assert!(err.contains("fmt.hea:3:") && err.contains("311"), "{err}");
    }

    #[test]
    fn annotations_parse_and_corruption_names_offset() {
        // N at 10, AUX "(N" on it, V at 30 (via SKIP of 15 then 5), end.
        let mut b: Vec<u8> = Vec::new();
        let word = |code: u16, v: u16| ((code << 10) | v).to_le_bytes();
        b.extend(word(1, 10));
        b.extend(word(63, 2));
        b.extend(b"(N");
        b.extend(word(59, 0));
        b.extend(0u16.to_le_bytes());
        b.extend(15u16.to_le_bytes());
        b.extend(word(5, 5));
        b.extend(word(28, 0));
        b.extend([0, 0]);
        let ann = parse_annotations(&b, Path::new("x.atr")).unwrap();
        assert_eq!(ann.len(), 3);
        assert_eq!(
            (ann[0].sample, ann[0].symbol(), ann[0].aux.as_deref()),
            (10, "N", Some("(N"))
        );
        assert_eq!((ann[1].sample, ann[1].symbol()), (30, "V"));
        assert!(ann[0].is_beat() && ann[1].is_beat() && !ann[2].is_beat());
        // AUX length running past the end.
        let mut bad = word(1, 10).to_vec();
        bad.extend(word(63, 200));
        bad.extend(b"ab");
        let err = parse_annotations(&bad, Path::new("x.atr"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("x.atr") && err.contains("byte offset 2"),
            "{err}"
        );
        let odd = [0x0a, 0x04, 0x01];
        let err = parse_annotations(&odd, Path::new("y.atr"))
            .unwrap_err()
            .to_string();
        assert!(err.contains("y.atr") && err.contains("offset 2"), "{err}");
    }
}
