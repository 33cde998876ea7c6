//! Python binding of onbeat.
