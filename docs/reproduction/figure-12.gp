set terminal pngcairo size 1520,1210 enhanced font ',10'
set output 'docs/reproduction/figure-12.png'
set multiplot layout 4,4 rowsfirst margins 0.06,0.98,0.05,0.934 spacing 0.06,0.062 title 'Figure 12 layout: pre-compression 0.2 m, plate 0.2 m (paper: 0.200 m, 0.2 m), sweep paper-coarse. Pull-off force (POF) across, static friction (SF) down' noenhanced
set xrange [0:143.9]
set yrange [0:1400.6]
set grid
set key left top samplen 1 spacing 0.9 font ',8'
set xlabel 'sinkage z [mm]' offset 0,0.5
set ylabel 'p [kPa]' offset 1.5,0
set title 'SF 0.2, POF 0 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 0 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1772, n = 1.13'
set title 'SF 0.2, POF -20 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 2 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 3 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 2113, n = 0.53'
set title 'SF 0.2, POF -40 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 4 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 5 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 3208, n = 0.62'
set title 'SF 0.2, POF -60 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 6 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 7 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 2888, n = 0.52'
set title 'SF 0.4, POF 0 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 8 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 9 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 5292, n = 1.12'
set title 'SF 0.4, POF -20 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 10 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 11 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 3694, n = 0.62'
set title 'SF 0.4, POF -40 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 12 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 13 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 3769, n = 0.54'
set title 'SF 0.4, POF -60 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 14 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 15 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 4255, n = 0.60'
set title 'SF 0.6, POF 0 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 16 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 17 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 5389, n = 1.05'
set title 'SF 0.6, POF -20 N (no result)' noenhanced
plot 1/0 notitle
set title 'SF 0.6, POF -40 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 18 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 19 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 3325, n = 0.58'
set title 'SF 0.6, POF -60 N' noenhanced
plot 'docs/reproduction/figure-12.dat' index 20 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-12.dat' index 21 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 6852, n = 0.84'
set title 'SF 0.8, POF 0 N (no result)' noenhanced
plot 1/0 notitle
set title 'SF 0.8, POF -20 N (no result)' noenhanced
plot 1/0 notitle
set title 'SF 0.8, POF -40 N (no result)' noenhanced
plot 1/0 notitle
set title 'SF 0.8, POF -60 N (no result)' noenhanced
plot 1/0 notitle
unset multiplot
