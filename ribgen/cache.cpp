// Filled in by the implementation of the header of the same name.
