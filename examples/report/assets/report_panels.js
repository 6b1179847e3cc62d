// SPDX-License-Identifier: MIT
// The report page's script, second part (after report.js, in the same script element): the error CDF, the
// east/north/up errors, the sigma consistency scatter, the distance between methods, the sky plot,
// C/N0 and the residuals per satellite; then it draws everything and marks data-report-ready.
(function(){
'use strict';
var R=window.canyonReport, D=R.D, el=R.el, fin=R.fin, visible=R.visible;
// 95th percentile (nearest rank) of the absolute finite values of `key` over the visible methods.
function p95abs(key){
  var all=[];
  for(var a=0;a<D.methods.length;a++){ var M=D.methods[a]; if(!visible[M.name]||!M[key]) continue;
    for(var j=0;j<M[key].length;j++) if(fin(M[key][j])) all.push(Math.abs(M[key][j])); }
  if(!all.length) return NaN;
  all.sort(function(p,q){return p-q;});
  return all[Math.max(0,Math.ceil(0.95*all.length)-1)];
}
// Axis limit of a signed chart: at most 3x the 95th percentile of |value| (so one outlier does not flatten it).
function capAbs(key){ var p=p95abs(key); return fin(p)&&p>0?3*p:Infinity; }
function colourOf(name){ for(var a=0;a<D.methods.length;a++) if(D.methods[a].name===name) return D.methods[a].colour; return '#444'; }

// ---- error CDF ----------------------------------------------------------------------------------
function cdfChart(){
  var svg=document.getElementById('chart-cdf'); if(!svg) return;
  var per=[], xmax=0, a, j;
  for(a=0;a<D.methods.length;a++){
    var M=D.methods[a], v=[];
    for(j=0;j<M.err.length;j++) if(fin(M.err[j])) v.push(M.err[j]);
    v.sort(function(p,q){return p-q;});
    per.push(v);
    if(visible[M.name]&&v.length) xmax=Math.max(xmax,v[Math.max(0,Math.ceil(0.95*v.length)-1)]);
  }
  xmax=xmax>0?1.5*xmax:1;
  var f=R.frame(svg,300,[0,xmax],[0,1],'horizontal error [m]','fraction of epochs',1240,false);
  for(var q=0;q<2;q++){ var y=[0.5,0.95][q];
    el('line',{'x1':f.left,'x2':f.left+f.pw,'y1':f.Y(y),'y2':f.Y(y),'stroke':'#999','stroke-dasharray':'2 3'},f.g); }
  for(a=0;a<D.methods.length;a++){
    var Ma=D.methods[a], w=per[a]; if(!w.length) continue;
    var d='M'+f.X(0).toFixed(1)+' '+f.Y(0).toFixed(1);
    for(j=0;j<w.length;j++) d+='H'+f.X(w[j]).toFixed(1)+'V'+f.Y((j+1)/w.length).toFixed(1);
    d+='H'+f.X(xmax*2).toFixed(1);
    var p=el('path',{'data-method':Ma.name,'d':d,'fill':'none','stroke':Ma.colour,'stroke-width':1.6},f.g);
    if(!visible[Ma.name]) p.style.display='none';
    el('title',{},p,Ma.name+': '+w.length+' epochs');
  }
}

// ---- sigma_h against error ------------------------------------------------------------------------
function consistencyChart(){
  var svg=document.getElementById('chart-consistency'); if(!svg) return;
  var xs=[], ys=[], a, j, parts=[];
  for(a=0;a<D.methods.length;a++){
    var M=D.methods[a]; if(!visible[M.name]) continue;
    var n=0,in1=0,in2=0;
    for(j=0;j<M.err.length;j++) if(fin(M.err[j])&&fin(M.sigma_h[j])){ xs.push(M.sigma_h[j]); ys.push(M.err[j]); n++; in1+=M.err[j]<=M.sigma_h[j]; in2+=M.err[j]<=2*M.sigma_h[j]; }
    if(n) parts.push(M.name+': '+(100*in1/n).toFixed(0)+' % within σ_h, '+(100*in2/n).toFixed(0)+' % within 2σ_h ('+n+' epochs)');
  }
  var q=function(v){ if(!v.length) return 1; var s=v.slice().sort(function(p,r){return p-r;}); return s[Math.max(0,Math.ceil(0.95*s.length)-1)]; };
  var lim=Math.max(q(xs),q(ys))*1.5||1;
  var f=R.frame(svg,420,[0,lim],[0,lim],'σ_h claimed by the method [m]','horizontal error [m]',1240,false);
  el('line',{'class':'one-to-one','x1':f.X(0),'y1':f.Y(0),'x2':f.X(lim),'y2':f.Y(lim),'stroke':'#888','stroke-width':1.5},f.g);
  for(a=0;a<D.methods.length;a++){
    var Mb=D.methods[a], g=el('g',{'data-method':Mb.name},f.g), idx=[];
    for(j=0;j<Mb.err.length;j++) if(fin(Mb.err[j])&&fin(Mb.sigma_h[j])) idx.push(j);
    var stride=Math.max(1,Math.ceil(idx.length/800));  // at most ~800 dots a method
    for(var k=0;k<idx.length;k+=stride){ var i=idx[k];
      el('circle',{'cx':f.X(Math.min(Mb.sigma_h[i],lim)).toFixed(1),'cy':f.Y(Math.min(Mb.err[i],lim)).toFixed(1),'r':2.2,'fill':Mb.colour,'fill-opacity':0.55},g); }
    if(!visible[Mb.name]) g.style.display='none';
  }
  var cap=document.getElementById('consistency-cap');
  if(cap) cap.textContent=parts.join('; ')+(parts.length?'. ':'')+'Values beyond the axes are drawn at its edge.';
}

// ---- satellites: sky plot, C/N0 ------------------------------------------------------------------
var SYS={G:'#1f77b4',R:'#17becf',E:'#2ca02c',C:'#ff7f0e',J:'#9467bd',I:'#8c564b',S:'#7f7f7f'};  // no red: red is NLOS
function satColour(sat,nlos){ if(nlos===1) return '#d7301f'; if(nlos===0) return '#2b6cb0'; return SYS[sat.charAt(0)]||'#555'; }
// Runs of one satellite's samples: a new run where the LOS/NLOS state or the use changes, or after a gap.
function runs(S,ok){
  var out=[], cur=null;
  for(var j=0;j<S.t.length;j++){
    if(!ok(j)){ cur=null; continue; }
    var key=String(S.nlos[j])+'/'+S.used[j];
    if(!cur||cur.key!==key||S.t[j]-S.t[cur.idx[cur.idx.length-1]]>5){ cur={key:key,idx:[],nlos:S.nlos[j],used:S.used[j]}; out.push(cur); if(out.length>1&&j>0&&ok(j-1)&&S.t[j]-S.t[j-1]<=5) cur.idx.push(j-1); }
    cur.idx.push(j);
  }
  return out;
}
function skyPlot(){
  var svg=document.getElementById('chart-sky'); if(!svg||!D.sky) return;
  var W=420, C=W/2, Rr=W/2-30, a, j;
  svg.setAttribute('viewBox','0 0 '+W+' '+W);
  var P=function(el_,az){ var r=(90-el_)/90*Rr, t=az*Math.PI/180; return [C+r*Math.sin(t),C-r*Math.cos(t)]; };
  for(var e=0;e<=60;e+=30) el('circle',{'class':'grid','cx':C,'cy':C,'r':(90-e)/90*Rr,'fill':'none'},svg);
  el('text',{'x':C+4,'y':C-Rr/3*2-2},svg,'30°'); el('text',{'x':C+4,'y':C-Rr/3-2},svg,'60°');
  for(a=0;a<360;a+=90){ var q=P(0,a); el('line',{'class':'grid','x1':C,'y1':C,'x2':q[0],'y2':q[1]},svg);
    var lq=P(-8,a); el('text',{'x':lq[0],'y':lq[1]+4,'text-anchor':'middle'},svg,['N','E','S','W'][a/90]); }
  var sats=D.sky.sats;
  for(a=0;a<sats.length;a++){
    var S=sats[a], rs=runs(S,function(k){ return fin(S.el[k])&&fin(S.az[k])&&S.el[k]>=0; }), last=null;
    for(var r=0;r<rs.length;r++){
      var d=[];
      for(j=0;j<rs[r].idx.length;j++){ var i=rs[r].idx[j], p=P(S.el[i],S.az[i]); d.push((j?'L':'M')+p[0].toFixed(1)+' '+p[1].toFixed(1)); last=p; }
      el('path',{'data-sat':S.sat,'d':d.join(''),'fill':'none','stroke':satColour(S.sat,rs[r].nlos),'stroke-width':rs[r].used?2.2:1,'stroke-opacity':0.85},svg);
    }
    if(last) el('text',{'x':last[0]+3,'y':last[1]-3,'font-size':10},svg,S.sat);
  }
}
function cn0Chart(){
  var svg=document.getElementById('chart-cn0'); if(!svg||!D.sky) return;
  var sats=D.sky.sats, x0=Infinity,x1=-Infinity,y0=Infinity,y1=-Infinity,a,j;
  for(a=0;a<sats.length;a++) for(j=0;j<sats[a].t.length;j++) if(fin(sats[a].cn0[j])){
    x0=Math.min(x0,sats[a].t[j]); x1=Math.max(x1,sats[a].t[j]); y0=Math.min(y0,sats[a].cn0[j]); y1=Math.max(y1,sats[a].cn0[j]); }
  if(!isFinite(x0)){ x0=0; x1=1; y0=0; y1=50; }
  if(x1<=x0) x1=x0+1;
  var f=R.frame(svg,300,[x0,x1],[Math.floor(y0/5)*5,Math.ceil(y1/5)*5+1],'time since first epoch [s]','C/N0 [dB-Hz]',800,false);
  for(a=0;a<sats.length;a++){
    var S=sats[a], rs=runs(S,function(k){ return fin(S.cn0[k]); });
    for(var r=0;r<rs.length;r++){
      var d=[];
      for(j=0;j<rs[r].idx.length;j++){ var i=rs[r].idx[j]; d.push((j?'L':'M')+f.X(S.t[i]).toFixed(1)+' '+f.Y(S.cn0[i]).toFixed(1)); }
      var p=el('path',{'data-sat':S.sat,'d':d.join(''),'fill':'none','stroke':satColour(S.sat,rs[r].nlos),'stroke-width':1.1,'stroke-opacity':0.8},f.g);
      el('title',{},p,S.sat);
    }
  }
}

// ---- residuals per satellite (method and kind chosen) ----------------------------------------------
var selM=document.getElementById('satres-method'), selK=document.getElementById('satres-kind');
function satresChart(){
  var svg=document.getElementById('chart-satres'); if(!svg||!D.satres.length) return;
  var M=null, kind=selK?selK.value:'pr', a, j;
  for(a=0;a<D.satres.length;a++) if(D.satres[a].name===selM.value) M=D.satres[a];
  if(!M) M=D.satres[0];
  var per=M[kind], names=Object.keys(per).sort(), x0=Infinity,x1=-Infinity,all=[];
  for(a=0;a<names.length;a++){ var s=per[names[a]]; for(j=0;j<s[0].length;j++){ x0=Math.min(x0,s[0][j]); x1=Math.max(x1,s[0][j]); all.push(Math.abs(s[1][j])); } }
  all.sort(function(p,q){return p-q;});
  var lim=all.length?1.2*all[Math.max(0,Math.ceil(0.99*all.length)-1)]:1;
  if(!(lim>0)) lim=1;
  if(!isFinite(x0)){ x0=0; x1=1; }
  if(x1<=x0) x1=x0+1;
  var unit=kind==='pr'?'m':'m/s';
  var f=R.frame(svg,340,[x0,x1],[-lim,lim],'time since first epoch [s]',(kind==='pr'?'pseudorange':'Doppler')+' residual ['+unit+']',1240,false);
  el('line',{'x1':f.left,'x2':f.left+f.pw,'y1':f.Y(0),'y2':f.Y(0),'stroke':'#888'},f.g);
  for(a=0;a<names.length;a++){
    var S=per[names[a]], d=[], col='hsl('+Math.round((a*137.5)%360)+',65%,42%)';
    for(j=0;j<S[0].length;j++){ var gap=j>0&&S[0][j]-S[0][j-1]>5;
      d.push((j===0||gap?'M':'L')+f.X(S[0][j]).toFixed(1)+' '+f.Y(Math.max(-lim,Math.min(lim,S[1][j]))).toFixed(1)); }
    var p=el('path',{'data-sat':names[a],'d':d.join(''),'fill':'none','stroke':col,'stroke-width':1.1,'stroke-opacity':0.85},f.g);
    el('title',{},p,names[a]+' ('+S[0].length+' residuals)');
  }
  var cap=document.getElementById('satres-cap');
  if(cap) cap.textContent=M.name+', '+names.length+' satellites; axis at 1.2x the 99th percentile of |residual|, values beyond it drawn at the edge.';
}
if(selM){
  for(var i=0;i<D.satres.length;i++){ var o=document.createElement('option'); o.value=o.textContent=D.satres[i].name; selM.appendChild(o); }
  for(i=0;i<D.satres.length;i++) if(D.satres[i].name==='FGO-CV-SMM') selM.value='FGO-CV-SMM';
  selM.addEventListener('change',satresChart);
  if(selK) selK.addEventListener('change',satresChart);
}

R.hooks.push(function(){
  cdfChart();
  R.lineChart('chart-err-e','err_e',220,'east error [m]',false,capAbs);
  R.lineChart('chart-err-n','err_n',220,'north error [m]',false,capAbs);
  R.lineChart('chart-err-u','err_u',220,'up error [m]',false,capAbs);
  consistencyChart();
  if(D.diff_reference) R.lineChart('chart-diff','diff',300,'distance from '+D.diff_reference+' [m]',false,capAbs);
});
skyPlot();
cn0Chart();
satresChart();
R.start();
document.body.setAttribute('data-report-ready','1');
})();
