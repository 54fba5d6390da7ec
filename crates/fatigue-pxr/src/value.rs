//! Rust values to Vt values.
//!
//! Arrays travel as one bytes object viewed by numpy and handed to
//! `Vt.*Array.FromNumpy`: one memcpy, no Python object per element (FACTS.md measured
//! 120x between that and a list of Gf values). glam's layouts match Vt's: Vec3 is three
//! f32, Quat is (i, j, k, real) like numpy views of Gf.Quatf, and a column-major DMat4
//! has the same 16 doubles as GfMatrix4d's row-major, row-vector matrix.

use crate::error::{Context, PxrError};
use crate::python::Pxr;
use glam::{DMat4, Quat, Vec2, Vec3};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyList};

/// A value for an attribute default or time sample, borrowed from Rust memory.
#[derive(Debug, Clone, Copy)]
pub enum Value<'a> {
    Bool(bool),
    Int(i32),
    Float(f32),
    Double(f64),
    Token(&'a str),
    String(&'a str),
    Asset(&'a str),
    Vec3f(Vec3),
    Matrix4d(&'a DMat4),
    FloatArray(&'a [f32]),
    IntArray(&'a [i32]),
    Vec2fArray(&'a [Vec2]),
    Vec3fArray(&'a [Vec3]),
    QuatfArray(&'a [Quat]),
    /// Converted to half precision on the way (UsdSkel scales are half3[]).
    Half3Array(&'a [Vec3]),
    Matrix4dArray(&'a [DMat4]),
    TokenArray(&'a [String]),
    StringArray(&'a [String]),
}

impl Value<'_> {
    /// The Sdf value type name that fits this value ("point3f[]" etc. are roles of float3[]).
    pub fn default_type_name(&self) -> &'static str {
        match self {
            Value::Bool(_) => "bool",
            Value::Int(_) => "int",
            Value::Float(_) => "float",
            Value::Double(_) => "double",
            Value::Token(_) => "token",
            Value::String(_) => "string",
            Value::Asset(_) => "asset",
            Value::Vec3f(_) => "float3",
            Value::Matrix4d(_) => "matrix4d",
            Value::FloatArray(_) => "float[]",
            Value::IntArray(_) => "int[]",
            Value::Vec2fArray(_) => "float2[]",
            Value::Vec3fArray(_) => "float3[]",
            Value::QuatfArray(_) => "quatf[]",
            Value::Half3Array(_) => "half3[]",
            Value::Matrix4dArray(_) => "matrix4d[]",
            Value::TokenArray(_) => "token[]",
            Value::StringArray(_) => "string[]",
        }
    }

    /// Build the Python/Vt object.
    pub fn to_python<'py>(&self, pxr: &Pxr<'py>) -> Result<Bound<'py, PyAny>, PxrError> {
        let py = pxr.py;
        let ctx = || format!("converting a {} value for pxr", self.default_type_name());
        let obj = match *self {
            Value::Bool(v) => v
                .into_pyobject(py)
                .map(|b| b.to_owned().into_any())
                .context(ctx)?,
            Value::Int(v) => v.into_pyobject(py).map(|b| b.into_any()).context(ctx)?,
            Value::Float(v) => v.into_pyobject(py).map(|b| b.into_any()).context(ctx)?,
            Value::Double(v) => v.into_pyobject(py).map(|b| b.into_any()).context(ctx)?,
            Value::Token(v) | Value::String(v) => {
                v.into_pyobject(py).map(|b| b.into_any()).context(ctx)?
            }
            Value::Asset(v) => pxr
                .sdf
                .getattr("AssetPath")
                .and_then(|c| c.call1((v,)))
                .context(ctx)?,
            Value::Vec3f(v) => {
                let gf = pxr.module("pxr.Gf")?;
                gf.getattr("Vec3f")
                    .and_then(|c| c.call1((v.x, v.y, v.z)))
                    .context(ctx)?
            }
            Value::Matrix4d(m) => {
                let gf = pxr.module("pxr.Gf")?;
                let rows: Vec<f64> = m.to_cols_array().to_vec();
                let args = pyo3::types::PyTuple::new(py, rows).context(ctx)?;
                gf.getattr("Matrix4d")
                    .and_then(|c| c.call1(args))
                    .context(ctx)?
            }
            Value::FloatArray(v) => vt_array(
                pxr,
                "FloatArray",
                bytemuck::cast_slice(v),
                "float32",
                &[v.len()],
            )?,
            Value::IntArray(v) => vt_array(
                pxr,
                "IntArray",
                bytemuck::cast_slice(v),
                "int32",
                &[v.len()],
            )?,
            Value::Vec2fArray(v) => vt_array(
                pxr,
                "Vec2fArray",
                bytemuck::cast_slice(v),
                "float32",
                &[v.len(), 2],
            )?,
            Value::Vec3fArray(v) => vt_array(
                pxr,
                "Vec3fArray",
                bytemuck::cast_slice(v),
                "float32",
                &[v.len(), 3],
            )?,
            Value::QuatfArray(v) => vt_array(
                pxr,
                "QuatfArray",
                bytemuck::cast_slice(v),
                "float32",
                &[v.len(), 4],
            )?,
            Value::Half3Array(v) => {
                let halves: Vec<half::f16> = v
                    .iter()
                    .flat_map(|p| [p.x, p.y, p.z])
                    .map(half::f16::from_f32)
                    .collect();
                let bits: Vec<u16> = halves.iter().map(|h| h.to_bits()).collect();
                vt_array(
                    pxr,
                    "Vec3hArray",
                    bytemuck::cast_slice(&bits),
                    "float16",
                    &[v.len(), 3],
                )?
            }
            Value::Matrix4dArray(v) => {
                let flat: Vec<f64> = v.iter().flat_map(|m| m.to_cols_array()).collect();
                vt_array(
                    pxr,
                    "Matrix4dArray",
                    bytemuck::cast_slice(&flat),
                    "float64",
                    &[v.len(), 4, 4],
                )?
            }
            Value::TokenArray(v) => string_array(pxr, "TokenArray", v)?,
            Value::StringArray(v) => string_array(pxr, "StringArray", v)?,
        };
        Ok(obj)
    }
}

/// bytes -> numpy view -> Vt array (the single copy is Vt's own).
fn vt_array<'py>(
    pxr: &Pxr<'py>,
    vt_type: &str,
    bytes: &[u8],
    dtype: &str,
    shape: &[usize],
) -> Result<Bound<'py, PyAny>, PxrError> {
    let py = pxr.py;
    let ctx = || format!("building Vt.{vt_type} of {} elements", shape[0]);
    let buffer = PyBytes::new(py, bytes);
    let flat = pxr
        .np
        .getattr("frombuffer")
        .and_then(|f| f.call1((buffer, dtype)))
        .context(ctx)?;
    let shaped = if shape.len() > 1 {
        let shape = pyo3::types::PyTuple::new(py, shape).context(ctx)?;
        flat.call_method1("reshape", shape).context(ctx)?
    } else {
        flat
    };
    pxr.vt
        .getattr(vt_type)
        .and_then(|t| t.getattr("FromNumpy"))
        .and_then(|f| f.call1((shaped,)))
        .context(ctx)
}

fn string_array<'py>(
    pxr: &Pxr<'py>,
    vt_type: &str,
    items: &[String],
) -> Result<Bound<'py, PyAny>, PxrError> {
    let ctx = || format!("building Vt.{vt_type}");
    let list = PyList::new(pxr.py, items).context(ctx)?;
    pxr.vt
        .getattr(vt_type)
        .and_then(|t| t.call1((list,)))
        .context(ctx)
}

/// Reading back: a Vt array (or anything numpy can view) as raw little-endian bytes of `dtype`.
pub(crate) fn array_bytes<'py>(
    pxr: &Pxr<'py>,
    value: &Bound<'py, PyAny>,
    dtype: &str,
) -> Result<Vec<u8>, PxrError> {
    let ctx = || format!("reading an array as {dtype}");
    let arr = pxr
        .np
        .getattr("ascontiguousarray")
        .and_then(|f| f.call1((value, dtype)))
        .context(ctx)?;
    let bytes = arr.call_method0("tobytes").context(ctx)?;
    let bytes = bytes
        .cast::<PyBytes>()
        .map_err(|e| PxrError::python(ctx(), e.into()))?;
    Ok(bytes.as_bytes().to_vec())
}

pub(crate) fn read_f32s<'py>(
    pxr: &Pxr<'py>,
    value: &Bound<'py, PyAny>,
) -> Result<Vec<f32>, PxrError> {
    let bytes = array_bytes(pxr, value, "float32")?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}

pub(crate) fn read_f64s<'py>(
    pxr: &Pxr<'py>,
    value: &Bound<'py, PyAny>,
) -> Result<Vec<f64>, PxrError> {
    let bytes = array_bytes(pxr, value, "float64")?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}

pub(crate) fn read_i32s<'py>(
    pxr: &Pxr<'py>,
    value: &Bound<'py, PyAny>,
) -> Result<Vec<i32>, PxrError> {
    let bytes = array_bytes(pxr, value, "int32")?;
    Ok(bytemuck::pod_collect_to_vec(&bytes))
}

pub(crate) fn read_vec3s<'py>(
    pxr: &Pxr<'py>,
    value: &Bound<'py, PyAny>,
) -> Result<Vec<Vec3>, PxrError> {
    Ok(read_f32s(pxr, value)?
        .chunks_exact(3)
        .map(|c| Vec3::new(c[0], c[1], c[2]))
        .collect())
}

pub(crate) fn read_vec2s<'py>(
    pxr: &Pxr<'py>,
    value: &Bound<'py, PyAny>,
) -> Result<Vec<Vec2>, PxrError> {
    Ok(read_f32s(pxr, value)?
        .chunks_exact(2)
        .map(|c| Vec2::new(c[0], c[1]))
        .collect())
}

pub(crate) fn read_matrices<'py>(
    pxr: &Pxr<'py>,
    value: &Bound<'py, PyAny>,
) -> Result<Vec<DMat4>, PxrError> {
    Ok(read_f64s(pxr, value)?
        .chunks_exact(16)
        .map(DMat4::from_cols_slice)
        .collect())
}

/// A single Gf.Matrix4d as a DMat4.
pub(crate) fn read_matrix<'py>(
    pxr: &Pxr<'py>,
    value: &Bound<'py, PyAny>,
) -> Result<DMat4, PxrError> {
    let v = read_f64s(pxr, value)?;
    if v.len() != 16 {
        return Err(PxrError::Python {
            context: "reading a matrix".into(),
            message: format!("{} values", v.len()),
        });
    }
    Ok(DMat4::from_cols_slice(&v))
}
