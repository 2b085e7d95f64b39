//! Time-dependent hierarchies (thesis 5.6): any time between stored key frames as a valid
//! hierarchy, although the patches move between the key frames.
//!
//! * `merge`: [`merge_grids`], the intermediate grid hierarchy (5.6.1, eq. 5.3–5.5);
//! * `project`: each key frame's fields resampled once onto it (5.6.2);
//! * `flux`: density derivatives from the current ρv (eq. 5.9–5.10);
//! * `blend`: linear, Catmull-Rom Hermite and flux-Hermite interpolants as weights (eq. 5.6–5.8).
//!
//! [`KeyFrames`] holds the merged grid and the projections: a new time between the same key
//! frames costs only [`KeyFrames::interpolate`], one pass over the samples.

mod blend;
mod flux;
mod merge;
mod project;

use std::sync::Arc;

use rayon::prelude::*;

pub use merge::{merge_grids, LevelCounts, MergedGrid, MergedLevel};

use crate::decompose::KdTree;
use crate::model::{Centering, Hierarchy, Samples};
use crate::regrid::ClusterParams;
use crate::Error;

/// The density and velocity fields of flux-based derivatives (cell data).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FluxFields {
    pub density: String,
    pub velocity: [String; 3],
}

/// What [`KeyFrames::new`] merges and projects.
#[derive(Clone, Debug, PartialEq)]
pub struct KeyFrameRequest {
    /// Fields to carry; empty: every field that is valid, with the same centring, in every
    /// key frame.
    pub fields: Vec<String>,
    /// Berger–Rigoutsos parameters of the merged subgrids (5.6.1).
    pub cluster: ClusterParams,
    /// Fields for [`Interpolant::Flux`]; their derivatives are computed once, here.
    pub flux: Option<FluxFields>,
}

impl Default for KeyFrameRequest {
    fn default() -> Self {
        KeyFrameRequest {
            fields: Vec::new(),
            cluster: ClusterParams {
                efficiency: 0.8,
                min_extent: 2,
            },
            flux: None,
        }
    }
}

/// The temporal interpolant (5.6.2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolant {
    /// Piecewise linear between the two key frames around t (eq. 5.6): C0 in time.
    Linear,
    /// Cubic Hermite with Catmull-Rom derivatives (eq. 5.7–5.8): C1 in time; needs the key
    /// frames around the interval (one-sided derivatives at the first and last key frame), so
    /// at least 3 key frames.
    Hermite,
    /// Cubic Hermite of the density with derivatives −div(ρv) (eq. 5.9–5.10), from the two key
    /// frames around t; other fields linear. Needs [`KeyFrameRequest::flux`].
    Flux,
}

/// One projected field: per key frame, per merged patch, the samples.
struct ProjectedField {
    name: String,
    centering: Centering,
    frames: Vec<Vec<Samples>>,
}

/// Key frames merged onto one grid hierarchy and projected onto it: the cache of 5.6.2.
pub struct KeyFrames {
    times: Vec<f64>,
    grid: MergedGrid,
    fields: Vec<ProjectedField>,
    /// Per key frame, dρ/dt per merged patch, with the density field's index (Flux only).
    density_rate: Option<(usize, Vec<Vec<Samples>>)>,
}

impl KeyFrames {
    /// Merges the grids of `frames` (time, hierarchy; times strictly increasing) and projects
    /// the requested fields onto the merged grid. Fails, naming what is wrong, for fewer than 2
    /// key frames, unordered or non-finite times, key frames with different root grids or
    /// ratios, or a field missing, rejected or differently centred in some key frame.
    pub fn new(frames: &[(f64, Arc<Hierarchy>)], request: &KeyFrameRequest) -> Result<Self, Error> {
        if frames.len() < 2 {
            return Err(Error::InvalidArgument(format!(
                "temporal interpolation needs at least 2 key frames, got {}",
                frames.len()
            )));
        }
        let times: Vec<f64> = frames.iter().map(|(t, _)| *t).collect();
        if times.iter().any(|t| !t.is_finite()) || times.windows(2).any(|w| w[1] <= w[0]) {
            return Err(Error::InvalidArgument(format!(
                "key frame times must be finite and strictly increasing, got {times:?}"
            )));
        }
        let hs: Vec<&Hierarchy> = frames.iter().map(|(_, h)| h.as_ref()).collect();
        // The grids first: key frames of different runs then say so, not that fields differ.
        merge::check_compatible(&hs)?;
        let names = select_fields(&hs, request)?;
        let grid = merge_grids(&hs, &request.cluster)?;
        let kds: Vec<KdTree> = frames
            .iter()
            .map(|(_, h)| KdTree::build(h))
            .collect::<Result<_, Error>>()?;
        let indexes: Vec<project::FrameIndex> =
            hs.iter().map(|h| project::FrameIndex::new(h)).collect();
        let mut fields = Vec::with_capacity(names.len());
        for name in &names {
            let per_frame = (0..hs.len())
                .map(|k| {
                    let f = hs[k].field(name)?;
                    project::project_field(hs[k], &indexes[k], &kds[k], f, &grid)
                })
                .collect::<Result<Vec<_>, Error>>()?;
            fields.push(ProjectedField {
                name: name.clone(),
                centering: hs[0].field(name)?.centering,
                frames: per_frame,
            });
        }
        let density_rate = match &request.flux {
            None => None,
            Some(flux) => {
                let at = |n: &str| fields.iter().position(|f| f.name == n);
                let (Some(d), Some(v0), Some(v1), Some(v2)) = (
                    at(&flux.density),
                    at(&flux.velocity[0]),
                    at(&flux.velocity[1]),
                    at(&flux.velocity[2]),
                ) else {
                    return Err(Error::InvalidArgument(
                        "flux fields must be among the projected fields".into(),
                    ));
                };
                let rates = (0..hs.len())
                    .into_par_iter()
                    .map(|k| {
                        flux::density_rate(
                            &grid,
                            &fields[d].frames[k],
                            [
                                &fields[v0].frames[k],
                                &fields[v1].frames[k],
                                &fields[v2].frames[k],
                            ],
                        )
                    })
                    .collect::<Result<Vec<_>, Error>>()?;
                Some((d, rates))
            }
        };
        Ok(KeyFrames {
            times,
            grid,
            fields,
            density_rate,
        })
    }

    pub fn times(&self) -> &[f64] {
        &self.times
    }

    /// The merged grid hierarchy every interpolated time shares.
    pub fn grid(&self) -> &MergedGrid {
        &self.grid
    }

    /// Names of the projected fields.
    pub fn field_names(&self) -> Vec<&str> {
        self.fields.iter().map(|f| f.name.as_str()).collect()
    }

    /// The hierarchy at time `t` (within the key frames' times) by `method`. At a key frame's
    /// own time the samples are that key frame's projection exactly.
    pub fn interpolate(&self, t: f64, method: Interpolant) -> Result<Arc<Hierarchy>, Error> {
        let (i, s) = blend::interval(&self.times, t)?;
        let n = self.times.len();
        let weights = match method {
            Interpolant::Linear | Interpolant::Flux => blend::linear_weights(n, i, s),
            Interpolant::Hermite => {
                if n < 3 {
                    return Err(Error::InvalidArgument(format!(
                        "Hermite interpolation needs at least 3 key frames (Catmull-Rom \
                         derivatives from the neighbouring key frames), got {n}"
                    )));
                }
                blend::catmull_rom_weights(&self.times, i, s)
            }
        };
        let flux = match method {
            Interpolant::Flux => Some(self.density_rate.as_ref().ok_or_else(|| {
                Error::InvalidArgument(
                    "flux interpolation needs the density and velocity fields named when the key \
                     frames are projected (KeyFrameRequest::flux)"
                        .into(),
                )
            })?),
            _ => None,
        };
        let mut b = self.grid.builder()?;
        let num_patches = self.grid.num_patches();
        for (fi, f) in self.fields.iter().enumerate() {
            let id = b.add_field(&f.name, f.centering);
            let patches: Vec<Samples> = (0..num_patches)
                .into_par_iter()
                .map(|p| match flux {
                    Some((d, rates)) if *d == fi => {
                        let w = blend::hermite_weights(self.times[i + 1] - self.times[i], s);
                        blend::blend(&[
                            (&f.frames[i][p], w[0]),
                            (&f.frames[i + 1][p], w[1]),
                            (&rates[i][p], w[2]),
                            (&rates[i + 1][p], w[3]),
                        ])
                    }
                    _ => {
                        let sources: Vec<(&Samples, f64)> =
                            (0..n).map(|k| (&f.frames[k][p], weights[k])).collect();
                        blend::blend(&sources)
                    }
                })
                .collect();
            let mut patches = patches.into_iter();
            for (l, lv) in self.grid.levels.iter().enumerate() {
                for (m, g) in lv.boxes.iter().enumerate() {
                    if let Some(samples) = patches.next() {
                        b.set_samples(id, l, m, *g, samples)?;
                    }
                }
            }
        }
        b.build()
    }
}

/// The fields to project: those requested, checked in every key frame, or all common ones.
fn select_fields(frames: &[&Hierarchy], request: &KeyFrameRequest) -> Result<Vec<String>, Error> {
    let mut names = request.fields.clone();
    if names.is_empty() {
        names = frames[0]
            .fields()
            .iter()
            .filter(|f| {
                frames.iter().all(|h| {
                    h.field(&f.name)
                        .map(|g| g.centering == f.centering)
                        .unwrap_or(false)
                })
            })
            .map(|f| f.name.clone())
            .collect();
        if names.is_empty() {
            return Err(Error::InvalidArgument(
                "the key frames share no field (same name and centring, valid in each)".into(),
            ));
        }
    }
    if let Some(flux) = &request.flux {
        for n in std::iter::once(&flux.density).chain(flux.velocity.iter()) {
            if !names.contains(n) {
                names.push(n.clone());
            }
        }
    }
    for n in &names {
        let c0 = frames[0].field(n).map_err(|e| in_frame(0, e))?.centering;
        for (k, h) in frames.iter().enumerate().skip(1) {
            let c = h.field(n).map_err(|e| in_frame(k, e))?.centering;
            if c != c0 {
                return Err(Error::InvalidField(format!(
                    "field '{n}' is {c:?}-centred in key frame {k} but {c0:?}-centred in key \
                     frame 0"
                )));
            }
        }
    }
    if let Some(flux) = &request.flux {
        for n in std::iter::once(&flux.density).chain(flux.velocity.iter()) {
            if frames[0].field(n)?.centering != Centering::Cell {
                return Err(Error::InvalidField(format!(
                    "flux interpolation: field '{n}' must be cell data (face fluxes of ρv, eq. \
                     5.10)"
                )));
            }
        }
    }
    Ok(names)
}

fn in_frame(k: usize, e: Error) -> Error {
    match e {
        Error::InvalidArgument(m) => Error::InvalidArgument(format!("key frame {k}: {m}")),
        Error::InvalidField(m) => Error::InvalidField(format!("key frame {k}: {m}")),
        Error::InvalidHierarchy(m) => Error::InvalidHierarchy(format!("key frame {k}: {m}")),
        Error::Aborted => Error::Aborted,
    }
}
