"""The minimum over every disturbance direction, beyond the 76 of eq. (35).

- resisted.py: the disturbances each pattern resists, as facets (LP 34 in closed form);
- tiling.py: the first tiling of the sphere and the least-distance bound of one cell;
- pool.py: the patterns whose facets enter the bound, the cells' vertices and the frontier;
- exact.py: z(l) itself at one direction, max over patterns of LP (34);
- certify.py: the branch and bound that brackets the minimum (``--certify``);
- refine.py: its upper side alone (``--refine``).
"""
