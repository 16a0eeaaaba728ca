"""The pile radius rule of analysis::shape_from_profile (Supp. Table 1), for the scripts
that reimplement the library's definitions (compare_lammps_piles.py,
confirmatory_analysis.py): the first bin whose height is at or below `level` (1.25 d_p:
"1 d_p +- d_p/4"), linearly interpolated from the bin before; the last distance if none."""


def radius_at_level(distance, height, level):
    radius = distance[-1]
    for k in range(1, len(height)):
        if height[k] <= level:
            h0, h1 = height[k - 1], height[k]
            t = (h0 - level) / (h0 - h1) if h0 > h1 else 1.0
            return distance[k - 1] + min(max(t, 0.0), 1.0) * (distance[k] - distance[k - 1])
    return radius
