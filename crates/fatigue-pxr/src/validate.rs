//! `validate`: UsdValidation on the composed shot plus fatigue-usd's own rules.

use crate::error::{Context, PxrError};
use crate::python::Pxr;
use pyo3::prelude::*;
use std::path::Path;

/// Marker in customLayerData of every layer fatigue-usd writes.
pub const GENERATOR_KEY: &str = "generator";
pub const GENERATOR: &str = "fatigue-usd";

#[derive(Debug, Clone, serde::Serialize)]
pub struct Finding {
    /// "error" fails validation; "warning" is reported only.
    pub severity: &'static str,
    /// Which check ("UsdValidation:<validator>", "over-targets", "point-counts", ...).
    pub check: String,
    pub message: String,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct ValidationReport {
    pub shot: String,
    pub layers_checked: Vec<String>,
    pub findings: Vec<Finding>,
}

impl ValidationReport {
    pub fn passed(&self) -> bool {
        !self.findings.iter().any(|f| f.severity == "error")
    }
}

/// Validate a shot (or any layer): composed-stage validators, then our own checks on the
/// layers fatigue-usd wrote (those whose customLayerData says generator = fatigue-usd).
/// `samples_checked` bounds how many time samples per attribute the size checks read.
pub fn validate_shot(
    pxr: &Pxr<'_>,
    shot: &Path,
    samples_checked: usize,
) -> Result<ValidationReport, PxrError> {
    let source = shot.display().to_string();
    if !shot.exists() {
        return Err(PxrError::Asset {
            path: source,
            message: "no such file".into(),
        });
    }
    let ctx = || format!("{source}: validating");
    let stage = pxr
        .usd
        .getattr("Stage")
        .and_then(|s| s.call_method1("Open", (source.as_str(),)))
        .map_err(|e| PxrError::Asset {
            path: source.clone(),
            message: format!("cannot open as USD ({})", PxrError::python("open", e)),
        })?;
    let mut findings = Vec::new();

    // 1. Pixar's validators (usdchecker's successor).
    let validation = pxr.module("pxr.UsdValidation")?;
    let registry = validation
        .getattr("ValidationRegistry")
        .and_then(|r| r.call0())
        .context(ctx)?;
    let validators = registry
        .call_method0("GetOrLoadAllValidators")
        .context(ctx)?;
    let vctx = validation
        .getattr("ValidationContext")
        .and_then(|c| c.call1((validators,)))
        .context(ctx)?;
    let errors = vctx.call_method1("Validate", (&stage,)).context(ctx)?;
    let error_type = validation
        .getattr("ValidationErrorType")
        .and_then(|t| t.getattr("Error"))
        .context(ctx)?;
    for e in errors.try_iter().context(ctx)? {
        let e = e.context(ctx)?;
        let is_error = e
            .call_method0("GetType")
            .and_then(|t| t.eq(&error_type))
            .unwrap_or(false);
        let name = e
            .call_method0("GetIdentifier")
            .and_then(|n| n.str())
            .map(|s| s.to_string())
            .unwrap_or_default();
        let message = e
            .call_method0("GetErrorAsString")
            .and_then(|n| n.extract::<String>())
            .unwrap_or_default();
        findings.push(Finding {
            severity: if is_error { "error" } else { "warning" },
            check: format!("UsdValidation:{name}"),
            message,
        });
    }

    // 2. Our layers in the stage's layer stack.
    let stack = stage.call_method0("GetLayerStack").context(ctx)?;
    let mut ours = Vec::new();
    for layer in stack.try_iter().context(ctx)? {
        let layer = layer.context(ctx)?;
        let data = layer.getattr("customLayerData").context(ctx)?;
        let generator = data
            .get_item(GENERATOR_KEY)
            .ok()
            .and_then(|g| g.extract::<String>().ok());
        if generator.as_deref() == Some(GENERATOR) {
            ours.push(layer);
        }
    }
    let layer_names: Vec<String> = ours
        .iter()
        .map(|l| {
            l.getattr("identifier")
                .and_then(|i| i.extract::<String>())
                .unwrap_or_default()
        })
        .collect();
    let py_code = c"
def fatigue_checks(stage, layers, samples_checked):
    import os
    from pxr import Sdf, UsdGeom, UsdSkel, Usd
    out = []
    def err(check, msg): out.append(('error', check, msg))
    root = stage.GetRootLayer()
    up = UsdGeom.GetStageUpAxis(stage); mpu = UsdGeom.GetStageMetersPerUnit(stage)
    for layer in layers:
        name = os.path.basename(layer.identifier)
        root_spec = layer.pseudoRoot
        if root_spec.HasInfo('upAxis') and root_spec.GetInfo('upAxis') != up:
            err('units', '%s: upAxis %s differs from the stage %s' % (name, root_spec.GetInfo('upAxis'), up))
        if root_spec.HasInfo('metersPerUnit') and abs(root_spec.GetInfo('metersPerUnit') - mpu) > 1e-12:
            err('units', '%s: metersPerUnit %s differs from the stage %s' % (name, root_spec.GetInfo('metersPerUnit'), mpu))
        for dep in list(layer.subLayerPaths) + [str(p) for p in layer.GetCompositionAssetDependencies()]:
            if os.path.isabs(dep) or (len(dep) > 1 and dep[1] == ':'):
                err('relative-paths', '%s: absolute asset path %s' % (name, dep))
        def visit(path):
            spec = layer.GetObjectAtPath(path)
            if isinstance(spec, Sdf.PrimSpec):
                prim = stage.GetPrimAtPath(path)
                if spec.specifier == Sdf.SpecifierOver and not (prim and prim.IsDefined()):
                    err('over-targets', '%s: over %s lands on no prim the base defines' % (name, path))
            elif isinstance(spec, Sdf.AttributeSpec):
                value_type = str(spec.typeName)
                if value_type == 'asset':
                    v = spec.default
                    if v is not None and os.path.isabs(v.path):
                        err('relative-paths', '%s: %s is an absolute path %s' % (name, path, v.path))
        layer.Traverse(Sdf.Path.absoluteRootPath, visit)
    for prim in stage.Traverse():
        if prim.IsA(UsdGeom.Mesh):
            attr = UsdGeom.Mesh(prim).GetPointsAttr()
            rest = attr.Get(Usd.TimeCode.Default())
            counts = UsdGeom.Mesh(prim).GetFaceVertexIndicesAttr().Get()
            need = (max(counts) + 1) if counts else 0
            times = attr.GetTimeSamples()
            step = max(1, len(times) // max(1, samples_checked))
            for t in times[::step]:
                v = attr.Get(t)
                n = len(v) if v is not None else 0
                if (rest is not None and n != len(rest)) or n < need:
                    err('point-counts', '%s: %d points at time %s, base has %d' % (prim.GetPath(), n, t, len(rest) if rest is not None else -1))
                    break
        if prim.IsA(UsdSkel.Animation):
            anim = UsdSkel.Animation(prim)
            joints = anim.GetJointsAttr().Get() or []
            shapes = anim.GetBlendShapesAttr().Get() or []
            for getter, expect, what in ((anim.GetTranslationsAttr, len(joints), 'translations'), (anim.GetRotationsAttr, len(joints), 'rotations'), (anim.GetScalesAttr, len(joints), 'scales'), (anim.GetBlendShapeWeightsAttr, len(shapes), 'blendShapeWeights')):
                attr = getter()
                times = attr.GetTimeSamples()
                if expect and not times and attr.Get() is None and what != 'blendShapeWeights':
                    err('skel-animation', '%s: %s not authored (Hydra 2 drops the geometry)' % (prim.GetPath(), what))
                step = max(1, len(times) // max(1, samples_checked))
                for t in times[::step]:
                    v = attr.Get(t)
                    if v is None or len(v) != expect:
                        err('skel-animation', '%s: %s has %d entries at time %s, expected %d' % (prim.GetPath(), what, len(v) if v is not None else 0, t, expect))
                        break
    return out
";
    let globals = pyo3::types::PyDict::new(pxr.py);
    pxr.py.run(py_code, Some(&globals), None).context(ctx)?;
    let check = globals
        .get_item("fatigue_checks")
        .context(ctx)?
        .ok_or_else(|| PxrError::Python {
            context: ctx(),
            message: "check function missing".into(),
        })?;
    let layer_list = pyo3::types::PyList::new(pxr.py, &ours).context(ctx)?;
    let results: Vec<(String, String, String)> = check
        .call1((&stage, layer_list, samples_checked))
        .and_then(|r| r.extract())
        .context(ctx)?;
    for (severity, check, message) in results {
        findings.push(Finding {
            severity: if severity == "error" {
                "error"
            } else {
                "warning"
            },
            check,
            message,
        });
    }
    if ours.is_empty() {
        findings.push(Finding {
            severity: "warning",
            check: "layers".into(),
            message: "no layer written by fatigue-usd in this stage's layer stack".into(),
        });
    }
    Ok(ValidationReport {
        shot: source,
        layers_checked: layer_names,
        findings,
    })
}
