//! Order-preserving dynamic-programming assignment of feature points to beats.
