//! Deictic (pointing) behaviour selection, thesis ch. 4.
