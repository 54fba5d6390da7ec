//! Delimited text captures: the project format (docs/capture-csv.md) and generic CSV/TSV.
//!
//! Leading `# key: value` lines carry metadata; then a header row; then one row per sample.
//! The delimiter (comma, tab, semicolon) is sniffed from the header. Columns map to roles by
//! name prefix and to units by suffix; the first column may be time (`time_s`, `time_ms`, `time`,
//! `t`), otherwise a sample rate must be declared (`# rate_hz:` or [`ReadOptions::rate_hz`]).

use crate::capture::{Capture, Channel, Event, EventKind, Role};
use crate::error::SignalError;
use crate::options::ReadOptions;
use std::path::Path;

/// Role and unit a column name implies, or None when it implies nothing.
pub(crate) fn role_from_name(name: &str) -> Option<(Role, &'static str)> {
    let n = name.trim().to_ascii_lowercase();
    let has = |p: &str| n.starts_with(p);
    let suffix = |s: &str| n.ends_with(s);
    if has("ekg") || has("ecg") {
        Some((
            Role::Ekg,
            if suffix("_mv") {
                "mV"
            } else if suffix("_v") {
                "V"
            } else {
                "uV"
            },
        ))
    } else if has("bvp") || has("ppg") || has("pleth") {
        Some((Role::Bvp, "au"))
    } else if has("gsr") || has("eda") || has("sc_") || n == "sc" {
        Some((
            Role::Gsr,
            if suffix("_counts") || suffix("_raw") {
                "counts"
            } else {
                "uS"
            },
        ))
    } else if has("resp") || has("rsp") {
        Some((Role::Resp, "au"))
    } else if has("temp") || has("skt") {
        Some((Role::Temp, if suffix("_f") { "F" } else { "C" }))
    } else if has("ttl") || has("sync") || has("trigger") {
        Some((Role::Ttl, "V"))
    } else if has("x_") || has("acc") || has("hr") {
        Some((Role::Other, "au"))
    } else {
        None
    }
}

/// Multiplier and offset from a declared unit to the role's canonical unit.
pub(crate) fn to_canonical(
    role: Role,
    unit: &str,
    options: &ReadOptions,
) -> Result<(f64, f64, &'static str), String> {
    let u = unit.trim().to_ascii_lowercase();
    Ok(match role {
        Role::Ekg => match u.as_str() {
            "uv" | "µv" => (1.0, 0.0, "uV"),
            "mv" => (1000.0, 0.0, "uV"),
            "v" => (1e6, 0.0, "uV"),
            _ => return Err(format!("EKG unit '{unit}' is not uV, mV or V")),
        },
        Role::Gsr => match (u.as_str(), options.gsr_gain) {
            (_, Some(gain)) => (gain, options.gsr_offset, "uS"),
            ("us" | "µs", None) => (1.0, 0.0, "uS"),
            ("counts", None) => {
                return Err("GSR in raw counts needs a gain (ReadOptions::gsr_gain)".into())
            }
            _ => return Err(format!("GSR unit '{unit}' is not uS or counts")),
        },
        Role::Temp => match u.as_str() {
            "c" | "degc" | "°c" => (1.0, 0.0, "degC"),
            // deg C = (F - 32) * 5 / 9
            "f" | "degf" | "°f" => (5.0 / 9.0, -32.0 * 5.0 / 9.0, "degC"),
            _ => return Err(format!("temperature unit '{unit}' is not C or F")),
        },
        Role::Ttl => (1.0, 0.0, "V"),
        Role::Bvp | Role::Resp | Role::Other => (1.0, 0.0, "au"),
    })
}

/// Read a CSV/TSV capture.
pub fn read(path: &Path, options: &ReadOptions) -> Result<Capture, SignalError> {
    let bytes = std::fs::read(path).map_err(|source| SignalError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse(&bytes, path, options)
}

/// Metadata from the leading comment lines.
#[derive(Debug, Default)]
struct Meta {
    rate_hz: Option<f64>,
    exercise_start_s: Option<f64>,
    exercise_end_s: Option<f64>,
}

/// Parse CSV/TSV capture bytes; `path` names the source in errors. Public for the fuzz targets.
pub fn parse(bytes: &[u8], path: &Path, options: &ReadOptions) -> Result<Capture, SignalError> {
    let err = |line: usize, message: String| SignalError::Parse {
        path: path.to_path_buf(),
        line,
        message,
    };
    // Leading comments and blank lines.
    let mut offset = 0;
    let mut line_no = 0;
    let mut meta = Meta::default();
    while offset < bytes.len() {
        let end = bytes[offset..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(bytes.len(), |p| offset + p + 1);
        let line = String::from_utf8_lossy(&bytes[offset..end]);
        let trimmed = line.trim();
        if !(trimmed.is_empty() || trimmed.starts_with('#')) {
            break;
        }
        line_no += 1;
        if let Some((key, value)) = trimmed.trim_start_matches('#').split_once(':') {
            let number = || {
                value
                    .trim()
                    .parse::<f64>()
                    .map_err(|_| err(line_no, format!("'{}' is not a number", value.trim())))
            };
            match key.trim() {
                "rate_hz" => meta.rate_hz = Some(number()?),
                "exercise_start_s" => meta.exercise_start_s = Some(number()?),
                "exercise_end_s" => meta.exercise_end_s = Some(number()?),
                _ => {}
            }
        }
        offset = end;
    }
    let header_line = line_no + 1;
    let body = &bytes[offset..];
    if body.is_empty() {
        return Err(err(header_line, "no header row".into()));
    }
    let first_line = body.split(|&b| b == b'\n').next().unwrap_or(body);
    let delimiter = [b'\t', b';', b',']
        .into_iter()
        .max_by_key(|d| first_line.iter().filter(|b| *b == d).count())
        .unwrap_or(b',');
    let mut reader = csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(true)
        .flexible(false)
        .from_reader(body);
    let headers: Vec<String> = reader
        .headers()
        .map_err(|e| err(header_line, e.to_string()))?
        .iter()
        .map(|h| h.trim().to_string())
        .collect();

    // Column plan: time column (scale to seconds) and channels.
    let first = headers
        .first()
        .map(|h| h.to_ascii_lowercase())
        .unwrap_or_default();
    let time_scale = match first.as_str() {
        "time_s" | "time" | "t" | "seconds" | "time (s)" | "timestamp_s" => Some(1.0),
        "time_ms" | "ms" | "time (ms)" => Some(0.001),
        _ => None,
    };
    let data_columns: Vec<usize> =
        (if time_scale.is_some() { 1 } else { 0 }..headers.len()).collect();
    if data_columns.is_empty() {
        return Err(err(
            header_line,
            "no channel columns after the time column".into(),
        ));
    }
    let mut plans = Vec::with_capacity(data_columns.len());
    for &c in &data_columns {
        let name = &headers[c];
        let (role, default_unit) = match (options.role_for(name), role_from_name(name)) {
            (Some(r), Some((_, u))) => (r, u),
            (Some(r), None) => (r, default_unit_for(r)),
            (None, Some(ru)) => ru,
            (None, None) => {
                return Err(err(
                    header_line,
                    format!("column '{name}' names no known role (ekg, bvp, gsr, resp, temp, ttl; x_ for others); give it a role in the options"),
                ))
            }
        };
        let unit = options.unit_for(name).unwrap_or(default_unit);
        let (scale, shift, canonical) = to_canonical(role, unit, options)
            .map_err(|m| err(header_line, format!("column '{name}': {m}")))?;
        plans.push((name.clone(), role, scale, shift, canonical));
    }

    let mut time: Vec<f64> = Vec::new();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); data_columns.len()];
    let mut record = csv::ByteRecord::new();
    loop {
        match reader.read_byte_record(&mut record) {
            Ok(false) => break,
            Ok(true) => {}
            Err(e) => {
                let line = e.position().map_or(0, |p| p.line() as usize) + header_line - 1;
                let message = match e.kind() {
                    csv::ErrorKind::UnequalLengths {
                        expected_len, len, ..
                    } => {
                        format!("row has {len} fields, the header has {expected_len} (truncated or malformed row)")
                    }
                    _ => e.to_string(),
                };
                return Err(err(line, message));
            }
        }
        let line = record.position().map_or(0, |p| p.line() as usize) + header_line - 1;
        if let Some(scale) = time_scale {
            let t = parse_number(&record[0]).map_err(|m| err(line, format!("time: {m}")))?;
            if !t.is_finite() {
                return Err(err(line, "time is not a finite number".into()));
            }
            let t = t * scale;
            if let Some(&prev) = time.last() {
                if t <= prev {
                    return Err(err(
                        line,
                        format!("time {t} s does not increase (previous row {prev} s)"),
                    ));
                }
            }
            time.push(t);
        }
        for (k, &c) in data_columns.iter().enumerate() {
            let v = parse_number(&record[c])
                .map_err(|m| err(line, format!("column '{}': {m}", headers[c])))?;
            let (_, _, scale, shift, _) = &plans[k];
            columns[k].push(v * scale + shift);
        }
    }
    let rows = columns[0].len();
    if rows == 0 {
        return Err(err(header_line, "header only: no data rows".into()));
    }
    let declared = options.rate_hz.or(meta.rate_hz);
    let (rate_hz, start_s) = match (time_scale, declared) {
        (Some(_), _) if rows >= 2 => {
            let span = time[rows - 1] - time[0];
            let measured = (rows - 1) as f64 / span;
            // Uniform sampling: every step within 1 % of the typical (median) step.
            let steps: Vec<f64> = time.windows(2).map(|w| w[1] - w[0]).collect();
            let step = crate::filters::median(&steps);
            if let Some(i) =
                (1..rows).find(|&i| ((time[i] - time[i - 1]) - step).abs() > 0.01 * step + 1e-9)
            {
                return Err(err(
                    header_line + 1 + i,
                    format!("time step {:.6} s differs from the usual step {step:.6} s: samples must be uniform", time[i] - time[i - 1]),
                ));
            }
            if let Some(d) = declared {
                if ((measured - d) / d).abs() > 0.01 {
                    return Err(err(header_line, format!("declared rate {d} Hz disagrees with the time column ({measured:.3} Hz)")));
                }
            }
            (declared.unwrap_or(measured), time[0])
        }
        (Some(_), Some(d)) => (d, time[0]),
        (Some(_), None) => {
            return Err(err(
                header_line + 1,
                "one row and no declared rate: cannot tell the sample rate".into(),
            ))
        }
        (None, Some(d)) => (d, 0.0),
        (None, None) => {
            return Err(err(
                header_line,
                "no time column (time_s / time_ms) and no declared rate (# rate_hz: or options)"
                    .into(),
            ))
        }
    };
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(err(
            header_line,
            format!("sample rate {rate_hz} must be positive"),
        ));
    }
    let channels = plans
        .into_iter()
        .zip(columns)
        .map(|((name, role, _, _, unit), samples)| Channel {
            name,
            role,
            unit: unit.to_string(),
            rate_hz,
            start_s,
            samples,
        })
        .collect();
    let mut events = Vec::new();
    if let Some(t) = meta.exercise_start_s {
        events.push(Event {
            time_s: t,
            kind: EventKind::ExerciseStart,
            label: "exercise start".into(),
        });
    }
    if let Some(t) = meta.exercise_end_s {
        events.push(Event {
            time_s: t,
            kind: EventKind::ExerciseEnd,
            label: "exercise end".into(),
        });
    }
    Ok(Capture {
        source: path.to_path_buf(),
        format: "csv".into(),
        channels,
        events,
    })
}

fn default_unit_for(role: Role) -> &'static str {
    match role {
        Role::Ekg => "uV",
        Role::Gsr => "uS",
        Role::Temp => "C",
        Role::Ttl => "V",
        _ => "au",
    }
}

/// A field as f64: empty, "nan" and "inf" are gaps (NaN/inf, repaired later and reported).
fn parse_number(field: &[u8]) -> Result<f64, String> {
    let text = std::str::from_utf8(field)
        .map_err(|_| "field is not UTF-8".to_string())?
        .trim();
    if text.is_empty() {
        return Ok(f64::NAN);
    }
    text.parse::<f64>()
        .map_err(|_| format!("'{text}' is not a number"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_str(text: &str, options: &ReadOptions) -> Result<Capture, SignalError> {
        parse(text.as_bytes(), Path::new("cap.csv"), options)
    }

    #[test]
    fn reads_project_format_with_units() {
        let text = "# fatigue-usd capture 1\n# rate_hz: 4\n# exercise_start_s: 0.25\ntime_s,ekg_mv,gsr_us,temp_f,ttl_v\n0,1,2,32,0\n0.25,2,2.5,212,5\n0.5,,3,50,5\n";
        let cap = parse_str(text, &ReadOptions::default()).unwrap();
        assert_eq!(cap.channels.len(), 4);
        assert_eq!(cap.channels[0].role, Role::Ekg);
        assert_eq!(cap.channels[0].samples[1], 2000.0);
        assert!(cap.channels[0].samples[2].is_nan(), "empty cell is a gap");
        assert!((cap.channels[2].samples[1] - 100.0).abs() < 1e-9);
        assert_eq!(cap.channels[2].unit, "degC");
        assert_eq!(cap.channels[0].rate_hz, 4.0);
        assert_eq!(cap.event(EventKind::ExerciseStart).unwrap().time_s, 0.25);
    }

    #[test]
    fn generic_tsv_with_declared_rate_and_role_override() {
        let text = "lead\tbreath\n1\t2\n3\t4\n";
        let options = ReadOptions {
            rate_hz: Some(100.0),
            roles: vec![("lead".into(), Role::Ekg), ("breath".into(), Role::Resp)],
            ..Default::default()
        };
        let cap = parse_str(text, &options).unwrap();
        assert_eq!(cap.channels[0].role, Role::Ekg);
        assert_eq!(cap.channels[1].samples, vec![2.0, 4.0]);
        assert_eq!(cap.channels[1].rate_hz, 100.0);
    }

    fn error_of(text: &str, options: &ReadOptions) -> String {
        parse_str(text, options).unwrap_err().to_string()
    }

    #[test]
    fn bad_inputs_name_file_and_line() {
        let d = ReadOptions::default();
        let e = error_of("time_s,ekg_uv\n0,1\n0.5,2\n1.0\n", &d);
        assert!(
            e.starts_with("cap.csv:4:") && e.contains("truncated"),
            "{e}"
        );
        let e = error_of("# rate_hz: 2\ntime_s,ekg_uv\n", &d);
        assert!(
            e.starts_with("cap.csv:2:") && e.contains("header only"),
            "{e}"
        );
        let e = error_of("time_s,ekg_uv\n0,1\nnan,2\n", &d);
        assert!(e.starts_with("cap.csv:3:") && e.contains("finite"), "{e}");
        let e = error_of("time_s,ekg_uv\n0,1\n0.5,2\n0.5,3\n", &d);
        assert!(
            e.starts_with("cap.csv:4:") && e.contains("does not increase"),
            "{e}"
        );
        let e = error_of("time_s,ekg_uv,banana\n0,1,2\n", &d);
        assert!(e.starts_with("cap.csv:1:") && e.contains("banana"), "{e}");
        let e = error_of("# rate_hz: 100\ntime_s,ekg_uv\n0,1\n0.5,2\n1.0,3\n", &d);
        assert!(
            e.starts_with("cap.csv:2:") && e.contains("disagrees"),
            "{e}"
        );
        let e = error_of("time_s,ekg_uv\n0,1\n0.5,abc\n", &d);
        assert!(e.starts_with("cap.csv:3:") && e.contains("abc"), "{e}");
        let e = error_of("ekg_uv\n1\n2\n", &d);
        assert!(e.contains("no declared rate"), "{e}");
        let e = error_of("time_s,ekg_uv\n0,1\n0.5,2\n1.0,3\n2.0,4\n", &d);
        assert!(e.starts_with("cap.csv:5:") && e.contains("uniform"), "{e}");
        let e = error_of("", &d);
        assert!(e.starts_with("cap.csv:1:"), "{e}");
    }
}
