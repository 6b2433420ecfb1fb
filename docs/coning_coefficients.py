import sympy as sp
x=sp.symbols('x')  # x = Omega*h
# cross_x(sep d) per sin^2(alpha), with angles a = x*i
def cross(i,j):
    ci0,ci1=sp.cos(x*i),sp.cos(x*(i+1)); si0,si1=sp.sin(x*i),sp.sin(x*(i+1))
    cj0,cj1=sp.cos(x*j),sp.cos(x*(j+1)); sj0,sj1=sp.sin(x*j),sp.sin(x*(j+1))
    # dtheta_y = sin a (cos t1 - cos t0), dtheta_z = sin a (sin t1 - sin t0); x-comp of cross = y_i z_j - z_i y_j
    return sp.simplify((ci1-ci0)*(sj1-sj0)-(si1-si0)*(cj1-cj0))
for N in [2,3,4]:
    exact = sp.Rational(1,2)*(N*x - sp.sin(N*x))   # 0.5*Om*sin^2*(H - sin(OmH)/Om) * Om... in units sin^2
    K=sp.symbols('K1:%d'%N)
    expr = sum(K[d-1]*cross(0,d) for d in range(1,N))
    ser = sp.series(expr-exact, x, 0, 2*N+2).removeO()
    eqs=[sp.expand(ser).coeff(x,p) for p in range(1,2*N+2)]
    eqs=[e for e in eqs if e!=0]
    sol=sp.solve(eqs[:N-1],K,dict=True)
    print(N,sol, [sp.simplify(e.subs(sol[0])) for e in eqs])
