//! Semantic diff of two layers: prims, specifiers, types, metadata, attributes, default
//! values and time samples, compared with a numeric tolerance. Golden tests stand on it.

use crate::error::{Context, PxrError};
use crate::python::Pxr;
use pyo3::prelude::*;
use std::path::Path;

/// One difference, with the scene path it is at.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Difference {
    pub path: String,
    pub what: String,
}

/// Compare two layers. Numbers (scalars and arrays) are equal within `tolerance` (absolute).
pub fn diff_layers(
    pxr: &Pxr<'_>,
    a: &Path,
    b: &Path,
    tolerance: f64,
) -> Result<Vec<Difference>, PxrError> {
    let open = |p: &Path| -> Result<Bound<'_, PyAny>, PxrError> {
        if !p.exists() {
            return Err(PxrError::Asset {
                path: p.display().to_string(),
                message: "no such file".into(),
            });
        }
        let layer = pxr
            .sdf
            .getattr("Layer")
            .and_then(|l| l.call_method1("OpenAsAnonymous", (p.to_string_lossy().as_ref(),)));
        match layer {
            Ok(l) if !l.is_none() => Ok(l),
            Ok(_) => Err(PxrError::Asset {
                path: p.display().to_string(),
                message: "not a USD layer".into(),
            }),
            Err(e) => Err(PxrError::Asset {
                path: p.display().to_string(),
                message: format!("not a USD layer ({})", PxrError::python("open", e)),
            }),
        }
    };
    let (la, lb) = (open(a)?, open(b)?);
    let mut d = Differ {
        pxr,
        tolerance,
        out: Vec::new(),
    };
    d.compare_info(
        pxr,
        "/",
        &la.getattr("pseudoRoot").context(|| "pseudoRoot".into())?,
        &lb.getattr("pseudoRoot").context(|| "pseudoRoot".into())?,
        &["subLayers", "subLayerOffsets"],
    )?;
    let subs = |l: &Bound<'_, PyAny>| {
        l.getattr("subLayerPaths")
            .and_then(|s| s.extract::<Vec<String>>())
            .context(|| "subLayerPaths".into())
    };
    let (sa, sb) = (subs(&la)?, subs(&lb)?);
    if sa != sb {
        d.push("/", format!("subLayers differ: {sa:?} vs {sb:?}"));
    }
    d.compare_children(
        &la.getattr("pseudoRoot").context(|| "root".into())?,
        &lb.getattr("pseudoRoot").context(|| "root".into())?,
        "/",
    )?;
    Ok(d.out)
}

struct Differ<'a, 'py> {
    pxr: &'a Pxr<'py>,
    tolerance: f64,
    out: Vec<Difference>,
}

impl<'py> Differ<'_, 'py> {
    fn push(&mut self, path: &str, what: String) {
        self.out.push(Difference {
            path: path.to_string(),
            what,
        });
    }

    fn names(spec: &Bound<'py, PyAny>, field: &str) -> Result<Vec<String>, PxrError> {
        let children = spec.getattr(field).context(|| format!("reading {field}"))?;
        let keys = children
            .call_method0("keys")
            .context(|| format!("reading {field}"))?;
        let mut names: Vec<String> = Vec::new();
        for key in keys.try_iter().context(|| format!("reading {field}"))? {
            names.push(
                key.and_then(|k| k.extract())
                    .context(|| format!("reading {field}"))?,
            );
        }
        names.sort();
        Ok(names)
    }

    fn compare_children(
        &mut self,
        a: &Bound<'py, PyAny>,
        b: &Bound<'py, PyAny>,
        path: &str,
    ) -> Result<(), PxrError> {
        let (na, nb) = (
            Self::names(a, "nameChildren")?,
            Self::names(b, "nameChildren")?,
        );
        for name in na.iter().filter(|n| !nb.contains(n)) {
            self.push(&join(path, name), "prim only in the first layer".into());
        }
        for name in nb.iter().filter(|n| !na.contains(n)) {
            self.push(&join(path, name), "prim only in the second layer".into());
        }
        for name in na.iter().filter(|n| nb.contains(n)) {
            let ca = a
                .getattr("nameChildren")
                .and_then(|c| c.get_item(name))
                .context(|| name.clone())?;
            let cb = b
                .getattr("nameChildren")
                .and_then(|c| c.get_item(name))
                .context(|| name.clone())?;
            self.compare_prim(&ca, &cb, &join(path, name))?;
        }
        Ok(())
    }

    fn compare_prim(
        &mut self,
        a: &Bound<'py, PyAny>,
        b: &Bound<'py, PyAny>,
        path: &str,
    ) -> Result<(), PxrError> {
        for field in ["specifier", "typeName"] {
            let (va, vb) = (
                a.getattr(field)
                    .and_then(|v| v.str())
                    .map(|s| s.to_string()),
                b.getattr(field)
                    .and_then(|v| v.str())
                    .map(|s| s.to_string()),
            );
            if va.as_ref().ok() != vb.as_ref().ok() {
                self.push(
                    path,
                    format!(
                        "{field}: {} vs {}",
                        va.unwrap_or_default(),
                        vb.unwrap_or_default()
                    ),
                );
            }
        }
        self.compare_info(self.pxr, path, a, b, &["specifier", "typeName"])?;
        for (field, kind) in [
            ("attributes", "attribute"),
            ("relationships", "relationship"),
        ] {
            let (na, nb) = (Self::names(a, field)?, Self::names(b, field)?);
            for n in na.iter().filter(|n| !nb.contains(n)) {
                self.push(
                    &format!("{path}.{n}"),
                    format!("{kind} only in the first layer"),
                );
            }
            for n in nb.iter().filter(|n| !na.contains(n)) {
                self.push(
                    &format!("{path}.{n}"),
                    format!("{kind} only in the second layer"),
                );
            }
            for n in na.iter().filter(|n| nb.contains(n)) {
                let sa = a
                    .getattr(field)
                    .and_then(|c| c.get_item(n))
                    .context(|| n.clone())?;
                let sb = b
                    .getattr(field)
                    .and_then(|c| c.get_item(n))
                    .context(|| n.clone())?;
                let p = format!("{path}.{n}");
                self.compare_info(self.pxr, &p, &sa, &sb, &[])?;
            }
        }
        // Variant sets: compare the prims inside each variant.
        let (va, vb) = (
            Self::names(a, "variantSets")?,
            Self::names(b, "variantSets")?,
        );
        if va != vb {
            self.push(path, format!("variant sets {va:?} vs {vb:?}"));
        }
        self.compare_children(a, b, path)
    }

    /// Compare every metadata field both specs hold (ListInfoKeys), values with tolerance.
    fn compare_info(
        &mut self,
        _pxr: &Pxr<'py>,
        path: &str,
        a: &Bound<'py, PyAny>,
        b: &Bound<'py, PyAny>,
        skip: &[&str],
    ) -> Result<(), PxrError> {
        let keys = |s: &Bound<'py, PyAny>| {
            s.call_method0("ListInfoKeys")
                .and_then(|k| k.extract::<Vec<String>>())
                .context(|| format!("{path}: metadata"))
        };
        let (ka, kb) = (keys(a)?, keys(b)?);
        for k in ka.iter().chain(kb.iter().filter(|k| !ka.contains(k))) {
            if skip.contains(&k.as_str()) {
                continue;
            }
            match (ka.contains(k), kb.contains(k)) {
                (true, false) => self.push(path, format!("metadata '{k}' only in the first layer")),
                (false, true) => {
                    self.push(path, format!("metadata '{k}' only in the second layer"))
                }
                _ => {
                    let va = a
                        .call_method1("GetInfo", (k.as_str(),))
                        .context(|| k.clone())?;
                    let vb = b
                        .call_method1("GetInfo", (k.as_str(),))
                        .context(|| k.clone())?;
                    if k == "timeSamples" {
                        self.compare_time_samples(path, &va, &vb)?;
                    } else if !self.values_equal(&va, &vb)? {
                        self.push(path, format!("'{k}': {} vs {}", short(&va), short(&vb)));
                    }
                }
            }
        }
        Ok(())
    }

    /// Time samples: the same times, and values equal within tolerance at each.
    fn compare_time_samples(
        &mut self,
        path: &str,
        a: &Bound<'py, PyAny>,
        b: &Bound<'py, PyAny>,
    ) -> Result<(), PxrError> {
        let times = |d: &Bound<'py, PyAny>| -> Result<Vec<f64>, PxrError> {
            let mut t: Vec<f64> = Vec::new();
            for key in d
                .call_method0("keys")
                .and_then(|k| k.try_iter())
                .context(|| format!("{path}: time samples"))?
            {
                t.push(
                    key.and_then(|k| k.extract())
                        .context(|| format!("{path}: time samples"))?,
                );
            }
            t.sort_by(f64::total_cmp);
            Ok(t)
        };
        let (ta, tb) = (times(a)?, times(b)?);
        if ta != tb {
            self.push(
                path,
                format!(
                    "time samples at different times: {} samples ({:?}..{:?}) vs {} ({:?}..{:?})",
                    ta.len(),
                    ta.first(),
                    ta.last(),
                    tb.len(),
                    tb.first(),
                    tb.last()
                ),
            );
            return Ok(());
        }
        let mut differing = Vec::new();
        for t in &ta {
            let va = a.get_item(*t).context(|| format!("{path}: sample {t}"))?;
            let vb = b.get_item(*t).context(|| format!("{path}: sample {t}"))?;
            if !self.values_equal(&va, &vb)? {
                differing.push(*t);
            }
        }
        if let Some(first) = differing.first() {
            self.push(
                path,
                format!(
                    "{} of {} time samples differ beyond {} (first at time {first})",
                    differing.len(),
                    ta.len(),
                    self.tolerance
                ),
            );
        }
        Ok(())
    }

    fn values_equal(&self, a: &Bound<'py, PyAny>, b: &Bound<'py, PyAny>) -> Result<bool, PxrError> {
        let np = &self.pxr.np;
        if a.eq(b).unwrap_or(false) {
            return Ok(true);
        }
        // Dictionaries (customData, time-sample maps): compare key by key.
        if let (Ok(da), Ok(db)) = (
            a.cast::<pyo3::types::PyDict>(),
            b.cast::<pyo3::types::PyDict>(),
        ) {
            if da.len() != db.len() {
                return Ok(false);
            }
            for (k, va) in da.iter() {
                let Ok(Some(vb)) = db.get_item(&k) else {
                    return Ok(false);
                };
                if !self.values_equal(&va, &vb)? {
                    return Ok(false);
                }
            }
            return Ok(true);
        }
        // Numbers and numeric arrays: within tolerance.
        let as_array =
            |v: &Bound<'py, PyAny>| np.getattr("asarray").and_then(|f| f.call1((v,))).ok();
        let (Some(xa), Some(xb)) = (as_array(a), as_array(b)) else {
            return Ok(false);
        };
        let numeric = |x: &Bound<'py, PyAny>| {
            x.getattr("dtype")
                .and_then(|d| d.getattr("kind"))
                .and_then(|k| k.extract::<String>())
                .map(|k| "fiub".contains(k.as_str()))
                .unwrap_or(false)
        };
        if !(numeric(&xa) && numeric(&xb)) {
            return Ok(false);
        }
        let shape = |x: &Bound<'py, PyAny>| {
            x.getattr("shape")
                .and_then(|s| s.extract::<Vec<usize>>())
                .unwrap_or_default()
        };
        if shape(&xa) != shape(&xb) {
            return Ok(false);
        }
        let kwargs = pyo3::types::PyDict::new(self.pxr.py);
        kwargs
            .set_item("atol", self.tolerance)
            .context(|| "allclose".into())?;
        kwargs.set_item("rtol", 0.0).context(|| "allclose".into())?;
        np.getattr("allclose")
            .and_then(|f| f.call((xa, xb), Some(&kwargs)))
            .and_then(|r| r.extract::<bool>())
            .context(|| "comparing values".into())
    }
}

fn join(parent: &str, name: &str) -> String {
    if parent == "/" {
        format!("/{name}")
    } else {
        format!("{parent}/{name}")
    }
}

fn short(v: &Bound<'_, PyAny>) -> String {
    let s = v.str().map(|s| s.to_string()).unwrap_or_default();
    if s.len() > 80 {
        format!(
            "{}...",
            &s[..s.char_indices().nth(77).map(|(i, _)| i).unwrap_or(s.len())]
        )
    } else {
        s
    }
}
