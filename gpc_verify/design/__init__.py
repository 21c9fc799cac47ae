"""The designs of Theorems 1-2 and Corollaries 1-2 (Riccati equations, LMI/SDP conditions), the audit of
given gains, the design result and its export."""
