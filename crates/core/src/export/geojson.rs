//! GeoJSON (RFC 7946): one FeatureCollection holding the route as a
//! LineString, the grid path as a LineString, each waypoint as a Point with
//! its time of arrival and ground speed, and with `--fence` the blocked
//! regions as Polygons. Positions are [longitude, latitude, altitude AMSL]
//! (longitudes in -180..180, 7 decimals); polygon rings are closed, outer
//! rings counter-clockwise and holes clockwise (the right-hand rule).

use serde_json::{Value, json};

use super::qgc::{round2, round7};
use super::{Plan, wrap_lon};
use crate::grid::Metrics;

fn pos(lat: f64, lon: f64, alt: f64) -> Value {
    json!([round7(wrap_lon(lon)), round7(lat), round2(alt)])
}

fn metrics(m: &Metrics) -> Value {
    json!({
        "distance_km": m.distance_km,
        "flight_time_h": m.flight_time_h,
        "avg_speed_kmh": m.avg_speed_kmh,
        "risk_degree": m.risk_degree,
    })
}

/// The GeoJSON text.
pub fn render(plan: &Plan) -> String {
    let alt = plan.home.2;
    let mut features = vec![
        json!({
            "type": "Feature",
            "geometry": {
                "type": "LineString",
                "coordinates": plan.route.points.iter().zip(&plan.route_alt_m).map(|(p, &a)| pos(p.lat, p.lon, a)).collect::<Vec<_>>(),
            },
            "properties": {
                "kind": "route",
                "name": format!("{} route", plan.name),
                "clear": plan.route.clear,
                "within_turn_limit": plan.route.within_turn_limit,
                "within_range": plan.route.within_range,
                "metrics": metrics(&plan.route.metrics),
            },
        }),
        json!({
            "type": "Feature",
            "geometry": {
                "type": "LineString",
                "coordinates": plan.grid_path.iter().zip(&plan.grid_path_alt_m).map(|(&(la, lo), &a)| pos(la, lo, a)).collect::<Vec<_>>(),
            },
            "properties": {
                "kind": "grid-path",
                "name": format!("{} grid path ({}, seed {})", plan.name, plan.algorithm, plan.seed),
                "metrics": metrics(&plan.route.grid_path),
            },
        }),
    ];
    for w in &plan.waypoints.items {
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "Point", "coordinates": pos(w.lat, w.lon, w.amsl_m) },
            "properties": {
                "kind": "waypoint",
                "name": format!("WP{}", w.seq),
                "seq": w.seq,
                "eta": w.eta.to_rfc3339(),
                "eta_h": w.eta_h,
                "ground_speed_kmh": w.ground_speed_kmh,
                "alt_m": w.amsl_m,
                "leg_km": w.leg_km,
                "turn_deg": w.turn_deg,
            },
        }));
    }
    for (k, r) in plan.fence.iter().flatten().enumerate() {
        let mut rings = vec![r.outer.iter().map(|&(la, lo)| pos(la, lo, alt)).collect::<Vec<_>>()];
        for h in &r.holes {
            rings.push(h.iter().map(|&(la, lo)| pos(la, lo, alt)).collect());
        }
        // Positions in polygons carry no altitude: the region is a column.
        let rings: Vec<Value> = rings
            .into_iter()
            .map(|ring| Value::Array(ring.into_iter().map(|p| json!([p[0], p[1]])).collect()))
            .collect();
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "Polygon", "coordinates": rings },
            "properties": { "kind": "blocked", "name": format!("blocked region {}", k + 1), "cells": r.cells },
        }));
    }
    let doc = json!({
        "type": "FeatureCollection",
        "features": features,
    });
    let mut s = serde_json::to_string(&doc).unwrap_or_default();
    s.push('\n');
    s
}
