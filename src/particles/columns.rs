//! The columns of a particle store declared once: [`columns!`] writes the struct of one `Vec`
//! per attribute (struct of arrays), the struct of one particle's values, and what every store
//! needs to keep its columns the same length: `len`, `is_empty`, `push`, `swap_remove`,
//! `truncate`, `retain` and `permute` (the order of a [`super::sort::CellSort`]).

/// Declare a column store: `columns! { STORE / ROW / SCRATCH { pub name: Type => buffer, ... } }`
/// makes `STORE` (one `Vec<Type>` per column, the field's doc comments kept), `ROW` (one
/// particle's values, for `push`), and the methods above; `permute` gathers each column through
/// the `SCRATCH` field named after `=>` (columns of one type may share a buffer: it only holds
/// a column while that column is permuted).
macro_rules! columns {
    (
        $(#[$sm:meta])*
        $vis:vis struct $store:ident / $row:ident / $scratch:ident {
            $(#[$m0:meta])* pub $f0:ident : $t0:ty => $s0:ident,
            $( $(#[$m:meta])* pub $f:ident : $t:ty => $s:ident, )*
        }
    ) => {
        $(#[$sm])*
        $vis struct $store {
            $(#[$m0])* pub $f0: Vec<$t0>,
            $( $(#[$m])* pub $f: Vec<$t>, )*
        }

        /// One particle's values, for pushing.
        #[derive(Clone, Copy, Debug)]
        $vis struct $row {
            $(#[$m0])* pub $f0: $t0,
            $( $(#[$m])* pub $f: $t, )*
        }

        impl $store {
            pub fn len(&self) -> usize {
                self.$f0.len()
            }
            pub fn is_empty(&self) -> bool {
                self.$f0.is_empty()
            }
            pub fn push(&mut self, p: $row) {
                self.$f0.push(p.$f0);
                $( self.$f.push(p.$f); )*
            }
            /// Remove particle `i` (the last one takes its place).
            pub fn swap_remove(&mut self, i: usize) {
                self.$f0.swap_remove(i);
                $( self.$f.swap_remove(i); )*
            }
            pub fn truncate(&mut self, n: usize) {
                self.$f0.truncate(n);
                $( self.$f.truncate(n); )*
            }
            /// Keep the particles whose `keep` flag is set, in order (in place, one pass).
            pub fn retain(&mut self, keep: &[bool]) {
                assert_eq!(keep.len(), self.len());
                let mut j = 0;
                for (i, &k) in keep.iter().enumerate() {
                    if k {
                        if i != j {
                            self.$f0[j] = self.$f0[i];
                            $( self.$f[j] = self.$f[i]; )*
                        }
                        j += 1;
                    }
                }
                self.truncate(j);
            }
            /// Apply the order of a sort to every column: `col[k] = old col[order[k]]`.
            pub fn permute(&mut self, order: &[u32], s: &mut $scratch) {
                $crate::particles::sort::permute(&mut self.$f0, order, &mut s.$s0);
                $( $crate::particles::sort::permute(&mut self.$f, order, &mut s.$s); )*
            }
        }
    };
}
pub(crate) use columns;
