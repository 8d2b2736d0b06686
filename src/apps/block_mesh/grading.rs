//! Cell-size grading along a block edge: OpenFOAM's `gradingDescriptor(s)` and `lineDivide`.

/// One grading section: `(blockFraction nDivFraction expansionRatio)`; a plain number `r` is the
/// single section `(1 1 r)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GradingSection {
    pub block_fraction: f64,
    pub n_div_fraction: f64,
    pub expansion_ratio: f64,
}

/// The grading of one block edge: one or more sections (fractions normalised to sum to 1).
#[derive(Clone, Debug, PartialEq)]
pub struct Grading {
    pub sections: Vec<GradingSection>,
}

impl Grading {
    /// A single section with expansion ratio `r` (last cell / first cell).
    pub fn uniform_ratio(r: f64) -> Self {
        Grading {
            sections: vec![GradingSection {
                block_fraction: 1.0,
                n_div_fraction: 1.0,
                expansion_ratio: r,
            }],
        }
    }

    /// Sections as read from a list, normalised like `gradingDescriptors::normalise`.
    pub fn from_sections(mut sections: Vec<GradingSection>) -> Self {
        let sb: f64 = sections.iter().map(|s| s.block_fraction).sum();
        let sn: f64 = sections.iter().map(|s| s.n_div_fraction).sum();
        for s in &mut sections {
            s.block_fraction /= sb;
            s.n_div_fraction /= sn;
        }
        Grading { sections }
    }

    /// The grading seen from the other end of the edge (`gradingDescriptors::inv`).
    pub fn inv(&self) -> Self {
        Grading {
            sections: self
                .sections
                .iter()
                .rev()
                .map(|s| GradingSection {
                    block_fraction: s.block_fraction,
                    n_div_fraction: s.n_div_fraction,
                    expansion_ratio: 1.0 / s.expansion_ratio,
                })
                .collect(),
        }
    }

    /// The `n_div + 1` edge parameters in [0, 1] (OpenFOAM's `lineDivide`), same arithmetic.
    pub fn divisions(&self, n_div: usize) -> Vec<f64> {
        let mut d = vec![0.0; n_div + 1];
        d[n_div] = 1.0;
        let gd = &self.sections;
        if n_div >= gd.len() {
            let mut secn_divs = vec![0usize; gd.len()];
            let mut sum = 0i64;
            let mut secn_max = 0usize;
            for (i, s) in gd.iter().enumerate() {
                let nd = (s.n_div_fraction * n_div as f64 + 0.5) as i64;
                secn_divs[i] = nd.max(0) as usize;
                sum += nd;
                if s.n_div_fraction > gd[secn_max].n_div_fraction {
                    secn_max = i;
                }
            }
            if sum != n_div as i64 {
                let v = secn_divs[secn_max] as i64 + (n_div as i64 - sum);
                secn_divs[secn_max] = v.max(0) as usize;
            }
            let mut sec_start = d[0];
            let mut secn_start = 1usize;
            for (i, s) in gd.iter().enumerate() {
                let block_frac = s.block_fraction;
                let exp_ratio = s.expansion_ratio;
                let secn_div = secn_divs[i];
                let secn_end = secn_start + secn_div;
                if exp_ratio == 1.0 {
                    for (k, dk) in d.iter_mut().enumerate().take(secn_end).skip(secn_start) {
                        *dk =
                            sec_start + block_frac * (k - secn_start + 1) as f64 / secn_div as f64;
                    }
                } else {
                    let exp_fact = calc_gexp(exp_ratio, secn_div);
                    for (k, dk) in d.iter_mut().enumerate().take(secn_end).skip(secn_start) {
                        *dk = sec_start
                            + block_frac * (1.0 - exp_fact.powf((k - secn_start + 1) as f64))
                                / (1.0 - exp_fact.powf(secn_div as f64));
                    }
                }
                sec_start = d[secn_end - 1];
                secn_start = secn_end;
            }
        } else {
            for (i, di) in d.iter_mut().enumerate().take(n_div).skip(1) {
                *di = i as f64 / n_div as f64;
            }
        }
        d
    }
}

/// Geometric expansion factor between neighbouring cells for a total ratio over `n_div` cells.
fn calc_gexp(exp_ratio: f64, n_div: usize) -> f64 {
    if n_div > 1 {
        exp_ratio.powf(1.0 / (n_div as f64 - 1.0))
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_and_graded() {
        let d = Grading::uniform_ratio(1.0).divisions(4);
        assert_eq!(d, vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        let d = Grading::uniform_ratio(4.0).divisions(3);
        // cell sizes h, 2h, 4h: h = 1/7
        assert!((d[1] - 1.0 / 7.0).abs() < 1e-15);
        assert!((d[2] - 3.0 / 7.0).abs() < 1e-15);
        assert!((d[3] - 1.0).abs() < 1e-15);
        let inv = Grading::uniform_ratio(4.0).inv().divisions(3);
        assert!((inv[1] - 4.0 / 7.0).abs() < 1e-15);
    }

    #[test]
    fn multi_section() {
        let g = Grading::from_sections(vec![
            GradingSection {
                block_fraction: 0.2,
                n_div_fraction: 0.3,
                expansion_ratio: 4.0,
            },
            GradingSection {
                block_fraction: 0.6,
                n_div_fraction: 0.4,
                expansion_ratio: 1.0,
            },
            GradingSection {
                block_fraction: 0.2,
                n_div_fraction: 0.3,
                expansion_ratio: 0.25,
            },
        ]);
        let d = g.divisions(10);
        assert_eq!(d.len(), 11);
        // 3 + 4 + 3 divisions; the middle section is uniform over 0.2..0.8
        assert!((d[3] - 0.2).abs() < 1e-12);
        assert!((d[5] - 0.5).abs() < 1e-12);
        assert!((d[7] - 0.8).abs() < 1e-12);
        assert!((d[10] - 1.0).abs() < 1e-12);
    }
}
