# Actions against budget (Fig. 8): the data of fig8_actions_vs_budget.csv (series, x, xtick, y, err)
set title "Actions against budget (Fig. 8)"
set xlabel "budget (rollouts per decision)"
set ylabel "actions per retrieval"
set key outside right top
set grid ytics
set yrange [0:*]
set bars small
set logscale x 2
set offsets graph 0.05, graph 0.05, 0, 0
set xtics (10, 20, 50)
$s0 << EOD
10 3.02358396 0.124557378
20 2.72280702 0.180654955
50 2.59 0.160672616
EOD
$s1 << EOD
10 2.69642243 0.209136513
20 2.69005848 0.0994120399
50 2.69005848 0.0994120399
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS (100%)", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (100%)"
set terminal svg size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.svg"
replot
unset output
