set terminal pngcairo size 1160,1210 enhanced font ',10'
set output 'docs/reproduction/figure-10.png'
set multiplot layout 4,3 rowsfirst margins 0.06,0.98,0.05,0.934 spacing 0.06,0.062 title 'Figure 10 layout: pre-compression 0.01 m, plate 0.06 m (paper: 0.100 m, 0.2 m), sweep quick. Pull-off force (POF) across, static friction (SF) down' noenhanced
set xrange [0:35.975]
set yrange [0:685.717]
set grid
set key left top samplen 1 spacing 0.9 font ',8'
set xlabel 'sinkage z [mm]' offset 0,0.5
set ylabel 'p [kPa]' offset 1.5,0
set title 'SF 0.2, POF 0 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 0 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 141, n = 0.57'
set title 'SF 0.2, POF -30 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 2 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 3 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 17399, n = 1.24'
set title 'SF 0.2, POF -60 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 4 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 5 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 182293, n = 1.75'
set title 'SF 0.4, POF 0 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 6 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 7 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 421, n = 0.75'
set title 'SF 0.4, POF -30 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 8 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 9 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 16424, n = 1.08'
set title 'SF 0.4, POF -60 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 10 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 11 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 40542, n = 1.31'
set title 'SF 0.6, POF 0 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 12 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 13 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 18934, n = 1.77'
set title 'SF 0.6, POF -30 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 14 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 15 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 76615, n = 1.53'
set title 'SF 0.6, POF -60 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 16 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 17 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 93232, n = 1.47'
set title 'SF 0.8, POF 0 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 18 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 19 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 4447, n = 1.07'
set title 'SF 0.8, POF -30 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 20 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 21 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 15819, n = 1.16'
set title 'SF 0.8, POF -60 N' noenhanced
plot 'docs/reproduction/figure-10.dat' index 22 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-10.dat' index 23 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 24654, n = 1.24'
unset multiplot
