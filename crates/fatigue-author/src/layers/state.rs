//! state.usda: `FatigueAPI` applied on the character root, one time sample per frame.

use super::ShotBasics;
use fatigue_physiology::FrameParams;
use fatigue_pxr::{AttrOptions, Pxr, PxrError, Value, Variability};
use std::path::Path;

/// (attribute, unit, values) for every FatigueAPI attribute.
fn channels(params: &FrameParams) -> Vec<(&'static str, &'static str, &[f32])> {
    vec![
        ("fatigue:heartRate", "1/min", &params.heart_rate_bpm),
        ("fatigue:respirationRate", "1/min", &params.resp_rate_bpm),
        ("fatigue:lungVolume", "L", &params.lung_volume_l),
        ("fatigue:heartVolume", "mL", &params.heart_volume_ml),
        ("fatigue:flush", "1", &params.flush),
        ("fatigue:sweat", "1", &params.sweat),
        ("fatigue:activeSweatGlands", "1", &params.active_glands),
        ("fatigue:skinTemperature", "degC", &params.skin_temp_c),
        ("fatigue:exertion", "1", &params.exertion),
        ("fatigue:mouthOpen", "1", &params.mouth_open),
        ("fatigue:nostrilFlare", "1", &params.nostril_flare),
    ]
}

pub fn write(
    pxr: &Pxr<'_>,
    path: &Path,
    basics: &ShotBasics,
    root_prim: &str,
    params: &FrameParams,
    model: &str,
) -> Result<(), PxrError> {
    let layer = basics.create_layer(pxr, path, "state")?;
    layer.over(pxr, root_prim)?;
    layer.prepend_api_schemas(pxr, root_prim, &[fatigue_pxr::schema::API_NAME])?;
    layer.attribute_with_default(
        pxr,
        root_prim,
        "fatigue:model",
        "token",
        &AttrOptions {
            variability: Some(Variability::Uniform),
            ..Default::default()
        },
        Value::Token(model),
    )?;
    for (name, unit, values) in channels(params) {
        let key = name.trim_start_matches("fatigue:");
        let provenance = params
            .provenance
            .iter()
            .find(|(p, _)| parameter_matches(p, key))
            .map(|(_, v)| format!("{v:?}").to_lowercase());
        let mut custom = serde_json::json!({ "unit": unit });
        if let Some(p) = provenance {
            custom["provenance"] = serde_json::Value::String(p);
        }
        layer.attribute(
            pxr,
            root_prim,
            name,
            "float",
            &AttrOptions {
                custom_data: Some(custom),
                ..Default::default()
            },
        )?;
        let attr = layer.attribute_path(pxr, root_prim, name)?;
        for (frame, v) in values.iter().enumerate().take(basics.frame_count) {
            layer.set_time_sample(pxr, &attr, frame as f64, Value::Float(*v))?;
        }
    }
    layer.save()?;
    Ok(())
}

/// FrameParams' provenance keys use snake_case field names ("lung_volume_l"); match them
/// to the schema's camelCase attribute names by their leading word.
fn parameter_matches(field: &str, attribute: &str) -> bool {
    let field_head = field.split('_').next().unwrap_or(field);
    attribute
        .to_lowercase()
        .starts_with(&field_head.to_lowercase())
        || (field.starts_with("resp") && attribute.starts_with("respiration"))
        || (field.starts_with("active") && attribute.starts_with("activeSweat"))
        || (field.starts_with("skin") && attribute.starts_with("skinTemperature"))
}
