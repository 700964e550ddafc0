"""Controllers acting on the vehicle models (thesis Ch. 6–8 and modern designs).

The thesis's general 18-gain law is applied through ``plants.build(..., gains=...)``;
named special cases (relative steering, passive asymmetric secondary) arrive here.
"""
