//! The complete algorithm (paper section V.A). Being written for issue C.
