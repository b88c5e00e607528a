exp_a = 0.127891; exp_b = 0.369849; crit_A = 2171.32; crit_g = 5.08944; crit_Dc = 5.336
