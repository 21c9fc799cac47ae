"""Exact arithmetic: rational matrices, projections, the kinds of exact certificate, their checker and the
certificates of a design (LMI/Riccati conditions decided in rational numbers)."""
