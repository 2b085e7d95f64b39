//! Helpers the integration tests share (each test crate uses only some of them).
#![allow(dead_code)]

use samr::render::{Image, TransferFunction};

pub fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub fn length(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

pub fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = length(a);
    a.map(|x| x / l)
}

/// A four-entry colour and opacity ramp over `[vmin, vmax]`, opacities per 0.1 units.
pub fn ramp_tf(vmin: f64, vmax: f64) -> TransferFunction {
    TransferFunction::new(
        vmin,
        vmax,
        vec![
            [0.1, 0.2, 0.9, 0.0],
            [0.2, 0.8, 0.4, 0.15],
            [0.9, 0.7, 0.1, 0.35],
            [1.0, 0.2, 0.1, 0.6],
        ],
    )
    .unwrap()
    .with_unit_distance(0.1)
    .unwrap()
}

/// PSNR of two images over their premultiplied RGBA channels (peak 1).
pub fn psnr(a: &Image, b: &Image) -> f64 {
    let mse = a
        .rgba
        .iter()
        .zip(&b.rgba)
        .map(|(x, y)| ((x - y) as f64).powi(2))
        .sum::<f64>()
        / a.rgba.len() as f64;
    10.0 * (1.0 / mse).log10()
}
