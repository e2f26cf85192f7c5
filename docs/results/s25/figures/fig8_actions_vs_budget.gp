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
10 2.93269091 0.531898343
20 2.55619048 0.168154911
50 2.38095238 0
EOD
$s1 << EOD
10 2.94444444 0
20 2.86959064 0.0968472616
50 2.70578947 0.094839086
EOD
$s2 << EOD
10 2.70844612 0.148461534
20 2.73368421 0.094839086
50 2.6 0
EOD
$s3 << EOD
10 3.03121775 0.326509204
20 3.09313725 0.202008878
50 3.125 0
EOD
$s4 << EOD
10 2.81733746 0.210519614
20 2.87925697 0.171888545
50 2.94117647 0
EOD
set terminal pngcairo size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.png"
plot $s0 using 1:2:3 with yerrorlines lw 2 pt 7 title "MCTS (100%)", $s1 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (10%)", $s2 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (25%)", $s3 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (50%)", $s4 using 1:2:3 with yerrorlines lw 2 pt 7 title "MORE (100%)"
set terminal svg size 960,560 font "sans,11"
set output "fig8_actions_vs_budget.svg"
replot
unset output
