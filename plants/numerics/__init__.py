"""Generic LTI numerics shared by the layers above: margins of a return ratio, frequency
responses, balanced truncation."""
