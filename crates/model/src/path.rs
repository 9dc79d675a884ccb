//! Muscle path geometry: point sequences, lengths, lengthening speeds, moment arms.
