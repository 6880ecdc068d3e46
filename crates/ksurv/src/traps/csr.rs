//! [`Csr`]: lists of lists in two flat vectors, the traps' member and incidence indexes.

/// A compressed list of lists (`rows[i]` = `items[offsets[i]..offsets[i+1]]`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Csr {
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl Csr {
    /// Builds from rows.
    ///
    /// ```
    /// let c = ksurv::traps::Csr::from_rows([vec![1, 2], vec![], vec![0]]);
    /// assert_eq!(c.row(0), &[1, 2]);
    /// assert_eq!(c.len(), 3);
    /// ```
    pub fn from_rows<I: IntoIterator<Item = Vec<u32>>>(rows: I) -> Csr {
        let mut c = Csr {
            offsets: vec![0],
            items: Vec::new(),
        };
        for r in rows {
            c.push_row(&r);
        }
        c
    }

    /// Appends one row.
    pub fn push_row(&mut self, row: &[u32]) {
        if self.offsets.is_empty() {
            self.offsets.push(0);
        }
        self.items.extend_from_slice(row);
        self.offsets.push(self.items.len() as u32);
    }

    /// Row `i`.
    pub fn row(&self, i: usize) -> &[u32] {
        &self.items[self.offsets[i] as usize..self.offsets[i + 1] as usize]
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.offsets.len().saturating_sub(1)
    }

    /// `true` when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The transpose: row `j` lists the rows `i` that contain `j`, for `j < width` (and for
    /// every larger `j` that some row holds).
    ///
    /// ```
    /// let c = ksurv::traps::Csr::from_rows([vec![1, 2], vec![2]]);
    /// assert_eq!(c.transpose(3).row(2), &[0, 1]);
    /// assert_eq!(c.transpose(0).len(), 3);
    /// ```
    pub fn transpose(&self, width: usize) -> Csr {
        let width = self
            .items
            .iter()
            .map(|&j| j as usize + 1)
            .max()
            .map_or(width, |w| w.max(width));
        let mut counts = vec![0u32; width + 1];
        for &j in &self.items {
            counts[j as usize + 1] += 1;
        }
        for j in 0..width {
            counts[j + 1] += counts[j];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; self.items.len()];
        for i in 0..self.len() {
            for &j in self.row(i) {
                items[fill[j as usize] as usize] = i as u32;
                fill[j as usize] += 1;
            }
        }
        Csr {
            offsets: counts,
            items,
        }
    }
}
