//! Gas simulators stored column-wise, and the stable counting sort by cell.
//!
//! Per particle: position (24 B), velocity (24 B), tet (12 B), species (2 B), rotational energy
//! (8 B) and `vib_stride` vibrational levels (2 B each): 70 B for a species without vibration.
//! The sort gathers one column at a time through a reusable scratch buffer, so it adds 4 B (the
//! destination index) plus the widest column's scratch per particle, kept between steps.

use crate::foam::mesh_io::Vec3;
use crate::mesh::locate::Tet;
use rayon::prelude::*;

/// Marks a particle that left the domain (its `tet.cell`).
pub const GONE: u32 = u32::MAX;

#[derive(Clone, Debug, Default)]
pub struct Particles {
    pub position: Vec<Vec3>,
    pub velocity: Vec<Vec3>,
    pub tet: Vec<Tet>,
    pub species: Vec<u16>,
    pub erot: Vec<f64>,
    /// `vib_stride` levels per particle.
    pub vib: Vec<u16>,
    pub vib_stride: usize,
}

/// Reusable buffers of the sort.
#[derive(Default, Debug)]
pub struct SortScratch {
    order: Vec<u32>,
    counts: Vec<u32>,
    v3: Vec<Vec3>,
    tet: Vec<Tet>,
    f: Vec<f64>,
    u: Vec<u16>,
}

impl Particles {
    pub fn new(vib_stride: usize) -> Self {
        Particles {
            vib_stride,
            ..Default::default()
        }
    }
    pub fn len(&self) -> usize {
        self.position.len()
    }
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }
    pub fn reserve(&mut self, n: usize) {
        self.position.reserve(n);
        self.velocity.reserve(n);
        self.tet.reserve(n);
        self.species.reserve(n);
        self.erot.reserve(n);
        self.vib.reserve(n * self.vib_stride);
    }
    pub fn push(&mut self, x: Vec3, u: Vec3, tet: Tet, species: u16, erot: f64, vib: &[u16]) {
        self.position.push(x);
        self.velocity.push(u);
        self.tet.push(tet);
        self.species.push(species);
        self.erot.push(erot);
        debug_assert_eq!(vib.len(), self.vib_stride);
        self.vib.extend_from_slice(vib);
    }
    /// Append all particles of `o` (same stride).
    pub fn append(&mut self, o: &Particles) {
        self.position.extend_from_slice(&o.position);
        self.velocity.extend_from_slice(&o.velocity);
        self.tet.extend_from_slice(&o.tet);
        self.species.extend_from_slice(&o.species);
        self.erot.extend_from_slice(&o.erot);
        self.vib.extend_from_slice(&o.vib);
    }
    pub fn clear(&mut self) {
        self.position.clear();
        self.velocity.clear();
        self.tet.clear();
        self.species.clear();
        self.erot.clear();
        self.vib.clear();
    }

    /// Drop the particles marked [`GONE`] and sort the rest by cell, keeping the order within a
    /// cell (stable); `cell_start` (length n_cells + 1) receives where each cell's particles begin.
    /// The result depends only on the particle order before the call, never on threads.
    pub fn sort_by_cell(&mut self, n_cells: usize, cell_start: &mut Vec<u32>, s: &mut SortScratch) {
        let n = self.len();
        s.counts.clear();
        s.counts.resize(n_cells + 1, 0);
        for t in &self.tet {
            if t.cell != GONE {
                s.counts[t.cell as usize + 1] += 1;
            }
        }
        for c in 0..n_cells {
            s.counts[c + 1] += s.counts[c];
        }
        cell_start.clear();
        cell_start.extend_from_slice(&s.counts);
        let kept = s.counts[n_cells] as usize;
        // order[k] = old index of the particle that goes to k.
        s.order.clear();
        s.order.resize(kept, 0);
        for (i, t) in self.tet.iter().enumerate() {
            if t.cell != GONE {
                let slot = &mut s.counts[t.cell as usize];
                s.order[*slot as usize] = i as u32;
                *slot += 1;
            }
        }
        if kept == n && s.order.iter().enumerate().all(|(k, &i)| k as u32 == i) {
            return;
        }
        let order = &s.order;
        gather(&mut self.position, order, &mut s.v3);
        gather(&mut self.velocity, order, &mut s.v3);
        gather(&mut self.tet, order, &mut s.tet);
        gather(&mut self.species, order, &mut s.u);
        gather(&mut self.erot, order, &mut s.f);
        let st = self.vib_stride;
        if st > 0 {
            let old = &self.vib;
            if kept < PAR_MIN {
                s.u.clear();
                for &i in order {
                    s.u.extend_from_slice(&old[i as usize * st..(i as usize + 1) * st]);
                }
            } else {
                s.u.resize(kept * st, 0);
                s.u.par_chunks_mut(st)
                    .zip(order.par_iter())
                    .with_min_len(4096)
                    .for_each(|(dst, &i)| {
                        dst.copy_from_slice(&old[i as usize * st..(i as usize + 1) * st])
                    });
            }
            std::mem::swap(&mut self.vib, &mut s.u);
        }
    }

    /// Bytes per particle of the stored state (without the sort scratch).
    pub fn bytes_per_particle(vib_stride: usize) -> usize {
        24 + 24 + 12 + 2 + 8 + 2 * vib_stride
    }
}

/// Below this many particles a column is gathered on the calling thread: a parallel gather of
/// a small cloud costs more in fork-join latency (a stolen chunk waits for its thread to be
/// scheduled, milliseconds on a loaded machine) than the copy itself (~0.1 ms per 64k x 24 B).
const PAR_MIN: usize = 1 << 16;

fn gather<T: Copy + Send + Sync + Default>(col: &mut Vec<T>, order: &[u32], scratch: &mut Vec<T>) {
    let old = &*col;
    if order.len() < PAR_MIN {
        scratch.clear();
        scratch.extend(order.iter().map(|&i| old[i as usize]));
    } else {
        // After the first sort `scratch` is an old column at least this long: `resize` only
        // truncates (no fill pass).
        scratch.resize(order.len(), T::default());
        scratch
            .par_iter_mut()
            .zip(order.par_iter())
            .with_min_len(8192)
            .for_each(|(d, &i)| *d = old[i as usize]);
    }
    std::mem::swap(col, scratch);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sort_is_stable_and_drops_gone() {
        let mut p = Particles::new(1);
        let cells = [2u32, 0, GONE, 2, 1, 0];
        for (i, &c) in cells.iter().enumerate() {
            p.push(
                Vec3::new(i as f64, 0.0, 0.0),
                Vec3::zeros(),
                Tet {
                    cell: c,
                    face: 0,
                    pt: 0,
                },
                i as u16,
                i as f64,
                &[i as u16],
            );
        }
        let mut cs = Vec::new();
        let mut s = SortScratch::default();
        p.sort_by_cell(3, &mut cs, &mut s);
        assert_eq!(cs, vec![0, 2, 3, 5]);
        assert_eq!(p.species, vec![1, 5, 4, 0, 3]);
        assert_eq!(p.vib, vec![1, 5, 4, 0, 3]);
        assert_eq!(p.erot, vec![1.0, 5.0, 4.0, 0.0, 3.0]);
        assert_eq!(p.position[4].x, 3.0);
    }
}
